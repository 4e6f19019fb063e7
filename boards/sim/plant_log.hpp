// The plant log: the simulated world's truth as CSV (header row with units), filled at a fixed
// rate of plant steps into a static ring inside on_tick and written to the file only from
// Platform::idle(), i.e. outside the tick's tasks. A full ring drops rows and counts them.
#pragma once
#include <array>
#include <cstdint>
#include <cstdio>

#include "boards/sim/plant/plant.hpp"
#include "boards/sim/scenario.hpp"

namespace exo::sim {

struct PlantRow {
  double t_s;
  double finger_pos_m, finger_vel_mps, finger_intent, distal_pos_m;
  double finger_axis_m, finger_world_m[3];  // the chain's truth (Plant::finger_axis_m, finger_world_m)
  double coil_cmd_a, coil_current_a, coil_force_n, coil_temp_c, coil_i2t_a2s;
  double psd_err_m[2];
  double exo_theta_rad[2], exo_omega_radps[2], exo_dac_v[2], exo_motor_a[2];
  double puma_q_rad[6], puma_tau_nm[6], puma_wrist_m[3];
  double grip_force_n[3], ft_truth[6];
  std::uint32_t fault_active, fault_ever;
};

class PlantLog {
 public:
  static constexpr std::size_t kCapacity = 4096;

  bool open(const char* path, std::uint32_t groups, std::FILE* err);
  bool is_open() const { return f_ != nullptr; }
  void push(const Plant& p);                  // hot path: a copy into the ring
  void drain(std::size_t max_rows);            // idle: formatting and stdio
  void close();
  std::uint64_t rows_written() const { return written_; }
  std::uint64_t rows_dropped() const { return dropped_; }

 private:
  void write_header();
  void write_row(const PlantRow& r);
  std::FILE* f_ = nullptr;
  std::uint32_t groups_ = kAllLogGroups;
  std::array<PlantRow, kCapacity> ring_{};
  std::size_t head_ = 0, count_ = 0;
  std::uint64_t written_ = 0, dropped_ = 0;
  std::array<char, 1 << 16> buf_{};
};

}  // namespace exo::sim
