// A source of virtual surface positions for `hapticctl stream SOURCE` (CSV file, sine, ramp,
// the clay model). The streamer calls next() at the chosen rate with the latest telemetry.
#pragma once

namespace hapticctl {

struct FingerFeedback {
  double t_s = 0.0;           // firmware time of the sample
  double finger_pos_m = 0.0;  // along the rendered axis
  double finger_vel_mps = 0.0;
  double force_n = 0.0;       // contact force the firmware renders (coil force)
  bool valid = false;         // false until the first telemetry arrives
};

class SurfaceSource {
 public:
  virtual ~SurfaceSource() = default;
  // Surface position and velocity at the sample's time t_s (k / rate since the stream began). Returns false when the source is exhausted.
  virtual bool next(double t_s, const FingerFeedback& fb, double& pos_m, double& vel_mps) = 0;
};

}  // namespace hapticctl
