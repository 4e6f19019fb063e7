#include "firmware/app/telemetry_log.hpp"

namespace exo::app {

bool TelemetryLog::open(const char* path, std::FILE* err) {
  f_ = std::fopen(path, "w");
  if (!f_) {
    std::fprintf(err, "exohaptics: cannot write the telemetry log %s\n", path);
    return false;
  }
  std::setvbuf(f_, buf_.data(), _IOFBF, buf_.size());
  head_ = count_ = 0;
  written_ = dropped_ = 0;
  write_header(f_);
  return true;
}

void TelemetryLog::write_header(std::FILE* f) {
  std::fputs("tick,time_s,finger_pos_m,finger_vel_mps,surface_pos_m,force_cmd_n,force_act_n,coil_current_cmd_a,"
             "coil_current_act_a,psd1_err_m,psd2_err_m,exo_theta1_rad,exo_theta2_rad",
             f);
  for (int j = 1; j <= 6; ++j) std::fprintf(f, ",puma_q%d_rad", j);
  for (int j = 1; j <= 6; ++j) std::fprintf(f, ",puma_tau%d_nm", j);
  std::fputs(",ft_fx_n,ft_fy_n,ft_fz_n,ft_tx_nm,ft_ty_nm,ft_tz_nm,passivity_energy_j,passivity_damping_nspm,"
             "supervisor_state,fault_bits,y_puma_m,y_exo_m,e_psd_m\n",
             f);
}

void TelemetryLog::write_row(std::FILE* f, const TelemetrySample& s) {
  std::fprintf(f, "%llu,%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", static_cast<unsigned long long>(s.tick),
               s.time_s, s.finger_pos_m, s.finger_vel_mps, s.surface_pos_m, s.force_cmd_n, s.force_act_n,
               s.coil_current_cmd_a, s.coil_current_act_a, s.psd_err_m[0], s.psd_err_m[1], s.exo_theta_rad[0],
               s.exo_theta_rad[1]);
  for (double q : s.puma_q_rad) std::fprintf(f, ",%.9g", q);
  for (double t : s.puma_torque_nm) std::fprintf(f, ",%.9g", t);
  for (double v : s.ft) std::fprintf(f, ",%.9g", v);
  std::fprintf(f, ",%.9g,%.9g,%u,%u,%.9g,%.9g,%.9g\n", s.passivity_energy_j, s.passivity_damping_nspm,
               static_cast<unsigned>(s.supervisor_state), static_cast<unsigned>(s.fault_bits), s.y_puma_m, s.y_exo_m,
               s.e_psd_m);
}

void TelemetryLog::push(const TelemetrySample& s) {
  if (!f_) return;
  if (count_ == kCapacity) {
    ++dropped_;
    return;
  }
  ring_[(head_ + count_) % kCapacity] = s;
  ++count_;
}

void TelemetryLog::drain(std::uint64_t ns_left) {
  if (!f_) return;
  std::uint64_t budget = ns_left / kRowCostNs;
  if (budget > kMaxRowsPerIdle) budget = kMaxRowsPerIdle;
  for (std::uint64_t i = 0; i < budget && count_ > 0; ++i) {
    write_row(f_, ring_[head_]);
    head_ = (head_ + 1) % kCapacity;
    --count_;
    ++written_;
  }
}

void TelemetryLog::close() {
  if (!f_) return;
  while (count_ > 0) drain(kMaxRowsPerIdle * kRowCostNs);
  std::fclose(f_);
  f_ = nullptr;
}

}  // namespace exo::app
