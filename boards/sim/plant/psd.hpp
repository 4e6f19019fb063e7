// A linear position-sensitive device behind its 324 amplifier: a voltage proportional to the
// light spot's offset (the coil-to-yoke misalignment), saturating at the rails when the spot
// leaves the sensor, plus white noise from the plant's seeded generator. The ADC emulator
// quantises the voltage.
#pragma once
#include "boards/sim/plant/rng.hpp"
#include "firmware/rig/rig.hpp"

namespace exo::sim {

struct PsdParams {
  double volts_per_m = 1.0 / rig::kPsdMetresPerVolt[0];  // the rig's scale (both PSDs alike)
  double range_m = rig::kPsdSaturationV * rig::kPsdMetresPerVolt[0];  // spot leaves the sensor: ~5.7 mm
  double rail_v = 10.5;  // [A] a 324 on +-12 V swings to ~10.5 V: beyond the ADC's full scale
  double noise_v_rms = 2e-3;    // [A] about 0.4 LSB of the 12-bit +-10 V ADC
};

class Psd {
 public:
  PsdParams p{};
  bool forced_saturation = false;  // fault injection: output stuck at the rail
  double forced_sign = 1.0;

  double volts(double misalignment_m, Rng& rng) const {
    if (forced_saturation) return forced_sign * p.rail_v;
    double v;
    if (misalignment_m > p.range_m) {
      v = p.rail_v;
    } else if (misalignment_m < -p.range_m) {
      v = -p.rail_v;
    } else {
      v = p.volts_per_m * misalignment_m + p.noise_v_rms * rng.normal();
    }
    if (v > p.rail_v) v = p.rail_v;
    if (v < -p.rail_v) v = -p.rail_v;
    return v;
  }
};

}  // namespace exo::sim
