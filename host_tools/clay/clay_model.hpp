// The virtual clay (dissertation section 5.3.3, Fig. 5-13): a NURBS block whose top surface is
// streamed to the firmware, which renders a spring-damper wall of stiffness K around it. The clay
// reads back the finger position and the contact force from the telemetry:
//   - below the yield force F_y the clay is elastic: the surface stays where it is and the wall's
//     spring is all the finger feels (it springs back on release);
//   - at or above F_y it is plastic: the surface point under the finger is moved by direct FFD to
//     finger + F_y / K, so the wall's spring force stays at F_y while the finger pushes on
//     (Fig. 5-16 (d)); the surface never moves back up, so the dent stays.
// After a press to a finger depth d below the original surface the dent is d - F_y / K deep
// (with the finger at rest at its deepest point; see lead_periods).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "host_tools/clay/contact.hpp"
#include "host_tools/clay/direct_ffd.hpp"
#include "host_tools/clay/nurbs_volume.hpp"

namespace clay {

struct ClayParams {
  // The block: the volume's u, v, w run along world x, y, z; y is up (the axis the firmware
  // renders) and the top face is v = v_max. Defaults: 10 cm x 4 cm x 10 cm, top at y = -0.10 m
  // (where the dissertation's walls sit, section 5.2.1).
  std::array<int, 3> degree{3, 2, 3};
  std::array<int, 3> n_ctrl{11, 4, 11};
  Eigen::Vector3d origin_m{-0.05, -0.14, -0.05};  // lower corner
  Eigen::Vector3d size_m{0.10, 0.04, 0.10};
  // Where the finger touches the block (the exoskeleton renders one axis; the lateral position
  // is fixed for a session).
  double finger_x_m = 0.0;
  double finger_z_m = 0.0;
  // The wall the firmware renders around the streamed surface (must match the scene's).
  double stiffness_n_per_m = 2000.0;
  double yield_force_n = 3.0;
  // Cap on how fast the plastic surface may move, m/s (a jump of the streamed surface is a force
  // step at the finger).
  double max_flow_mps = 0.2;
  // Model update rate, Hz (30-100; slow updates feel "chunky", section 5.3.3).
  double rate_hz = 50.0;
  // Plastic flow places the surface where finger + F_y / K will be half a model period ahead
  // (lead_periods = 0.5), so a plain spring-damper wall's force averages F_y between updates
  // instead of rising above it by K v T. 0 (default) puts it at the current finger position, which
  // is exactly where the firmware's clay wall, yielding locally, has put it.
  double lead_periods = 0.0;
  // Flow starts when the force reaches start_fraction * F_y (the firmware clamps its clay force at
  // F_y, and the telemetry quantises it) and continues while it stays above hold_fraction * F_y
  // (a lead lowers the force just after an update).
  double start_fraction = 0.97;
  double hold_fraction = 0.8;
  // Contact search: nodal-mapping grid and Newton steps.
  int nodes = 17;
  int newton_steps = 6;
  // Telemetry convention: world y = axis_sign * finger_pos_m; the force that pushes the finger out
  // of the clay (upward) = force_sign * force_n.
  double axis_sign = 1.0;
  double force_sign = 1.0;
  // The scene file (relative to the clay file) whose clay primitive gives the stiffness, the yield
  // force, the surface position (the block's top) and the side; empty: the values above.
  std::string scene_path;
  // Outputs (empty: none): a PNG of the final state, and a PNG every png_every updates into
  // png_sequence_dir (rendered at the end, never inside the stream loop).
  std::string png_path;
  std::string png_sequence_dir;
  int png_every = 5;
  // The source reports itself exhausted after this long (0: never).
  double duration_s = 0.0;

  // Throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

struct TracePoint {
  double t_s = 0.0;
  double finger_m = 0.0;   // world y of the finger
  double surface_m = 0.0;  // world y of the clay surface under the finger (after this update)
  double force_n = 0.0;    // contact force, positive pushing the finger out
  bool contact = false;
  bool plastic = false;
};

class ClayModel {
 public:
  explicit ClayModel(const ClayParams& p);

  struct Step {
    double surface_m = 0.0;
    double surface_vel_mps = 0.0;
    bool contact = false;
    bool plastic = false;
    ContactResult where;
  };
  // One deformation step at time t_s with the finger's world height and velocity and the contact
  // force. valid = false (no telemetry yet): the surface is reported, nothing deforms.
  Step step(double t_s, double finger_m, double finger_vel_mps, double force_n, bool valid);

  const NurbsVolume& volume() const { return vol_; }
  const ClayParams& params() const { return p_; }
  const FaceSpec& face() const { return contact_.face(); }
  double rest_surface_m() const { return rest_surface_m_; }
  double surface_m() const { return last_.surface_m; }
  const Step& last() const { return last_; }
  const std::vector<TracePoint>& trace() const { return trace_; }  // updates with valid telemetry
  long n_updates() const { return n_updates_; }
  long n_plastic() const { return n_plastic_; }

 private:
  ClayParams p_;
  NurbsVolume vol_;
  SurfaceContact contact_;
  DirectFfd ffd_;
  double rest_surface_m_ = 0.0;
  std::optional<double> t_prev_;
  Step last_;
  std::vector<TracePoint> trace_;
  long n_updates_ = 0;
  long n_plastic_ = 0;
};

}  // namespace clay
