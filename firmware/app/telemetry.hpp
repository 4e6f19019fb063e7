// One telemetry sample: what the CSV log and the link's telemetry PDOs carry. SI units.
#pragma once
#include <array>
#include <cstdint>

namespace exo::app {

struct TelemetrySample {
  std::uint64_t tick = 0;
  double time_s = 0.0;
  double finger_pos_m = 0.0;        // along the rendered axis (dissertation eq. 5.1)
  double finger_vel_mps = 0.0;
  double y_puma_m = 0.0, y_exo_m = 0.0, e_psd_m = 0.0;  // eq. 5.1's terms (their sum: finger_pos_m)
  double surface_pos_m = 0.0;       // the active scene's surface (wall / streamed clay)
  std::uint16_t surface_seq = 0;    // the stream sample surface_pos_m was rendered from
  double force_cmd_n = 0.0;         // commanded coil force
  double force_act_n = 0.0;         // actual coil force (sim: plant; rig: k * measured current)
  double coil_current_cmd_a = 0.0;
  double coil_current_act_a = 0.0;
  std::array<double, 2> psd_err_m{};
  std::array<double, 2> exo_theta_rad{};
  std::array<double, 6> puma_q_rad{};
  std::array<double, 6> puma_torque_nm{};
  std::array<double, 6> ft{};
  double passivity_energy_j = 0.0;
  double passivity_damping_nspm = 0.0;
  std::uint8_t supervisor_state = 0;
  std::uint32_t fault_bits = 0;
};

}  // namespace exo::app
