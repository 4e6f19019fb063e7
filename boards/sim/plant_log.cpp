#include "boards/sim/plant_log.hpp"

#include "firmware/rig/rig.hpp"

namespace exo::sim {
namespace {
bool has(std::uint32_t groups, LogGroup g) { return (groups >> static_cast<unsigned>(g)) & 1u; }
}  // namespace

bool PlantLog::open(const char* path, std::uint32_t groups, std::FILE* err) {
  f_ = std::fopen(path, "w");
  if (!f_) {
    std::fprintf(err, "sim: cannot write the plant log %s\n", path);
    return false;
  }
  std::setvbuf(f_, buf_.data(), _IOFBF, buf_.size());  // static buffer: writing never allocates
  groups_ = groups;
  head_ = count_ = 0;
  written_ = dropped_ = 0;
  write_header();
  return true;
}

void PlantLog::write_header() {
  std::fputs("time_s", f_);
  if (has(groups_, LogGroup::kFinger))
    std::fputs(",finger_pos_m,finger_vel_mps,finger_intent_m_or_n,distal_pos_m,finger_axis_m,finger_world_x_m,"
               "finger_world_y_m,finger_world_z_m", f_);
  if (has(groups_, LogGroup::kCoil))
    std::fputs(",coil_current_cmd_a,coil_current_a,coil_force_n,coil_temp_c,coil_i2t_a2s", f_);
  if (has(groups_, LogGroup::kPsd)) std::fputs(",psd1_err_m,psd2_err_m", f_);
  if (has(groups_, LogGroup::kExo))
    std::fputs(",exo_theta1_rad,exo_theta2_rad,exo_omega1_radps,exo_omega2_radps,exo_dac1_v,exo_dac2_v,exo_motor1_a,exo_motor2_a", f_);
  if (has(groups_, LogGroup::kPuma)) {
    for (int j = 1; j <= 6; ++j) std::fprintf(f_, ",puma_q%d_rad", j);
    for (int j = 1; j <= 6; ++j) std::fprintf(f_, ",puma_tau%d_nm", j);
    std::fputs(",puma_wrist_x_m,puma_wrist_y_m,puma_wrist_z_m", f_);
  }
  if (has(groups_, LogGroup::kFt))
    std::fputs(",grip_fx_n,grip_fy_n,grip_fz_n,ft_fx_n,ft_fy_n,ft_fz_n,ft_tx_nm,ft_ty_nm,ft_tz_nm", f_);
  if (has(groups_, LogGroup::kFaults)) std::fputs(",fault_active_bits,fault_injected_bits", f_);
  std::fputc('\n', f_);
}

void PlantLog::push(const Plant& p) {
  if (!f_) return;
  if (count_ == kCapacity) {
    ++dropped_;
    return;
  }
  PlantRow& r = ring_[(head_ + count_) % kCapacity];
  r.t_s = p.time_s();
  r.finger_pos_m = p.finger.s.pos_m;
  r.finger_vel_mps = p.finger.s.vel_mps;
  r.finger_intent = p.finger_intent.value(p.time_s())[0];
  r.distal_pos_m = p.distal.s.pos_m;
  r.finger_axis_m = p.finger_axis_m();
  const V3 fw = p.finger_world_m();
  r.finger_world_m[0] = fw.x;
  r.finger_world_m[1] = fw.y;
  r.finger_world_m[2] = fw.z;
  r.coil_cmd_a = p.coil_current_cmd_a();
  r.coil_current_a = p.coil.s.current_a;
  r.coil_force_n = p.coil_force_n();
  r.coil_temp_c = p.coil.s.temp_c;
  r.coil_i2t_a2s = p.coil.s.i2t_a2s;
  const auto e = p.psd_error_m();
  for (unsigned i = 0; i < 2; ++i) {
    r.psd_err_m[i] = e[i];
    r.exo_theta_rad[i] = p.exo.s.theta_rad[i];
    r.exo_omega_radps[i] = p.exo.s.omega_radps[i];
    r.exo_dac_v[i] = p.exo_dac_v()[i];
    r.exo_motor_a[i] = p.exo.s.motor_current_a[i];
  }
  const Vec6 tau = p.puma_torque_applied_nm();
  for (unsigned j = 0; j < 6; ++j) {
    r.puma_q_rad[j] = p.puma.s.q_rad[j];
    r.puma_tau_nm[j] = tau[j];
  }
  if (has(groups_, LogGroup::kPuma)) {  // the wrist centre (the grip), base frame: forward kinematics
    V3 w{};
    double R[9], Jv[18];
    p.puma.wrist(p.puma.s.q_rad, w, R, Jv);
    r.puma_wrist_m[0] = w.x;
    r.puma_wrist_m[1] = w.y;
    r.puma_wrist_m[2] = w.z;
  }
  const V3 g = p.grip_force_n();
  r.grip_force_n[0] = g.x;
  r.grip_force_n[1] = g.y;
  r.grip_force_n[2] = g.z;
  const auto ft = p.ft_truth();
  for (unsigned k = 0; k < 6; ++k) r.ft_truth[k] = ft[k];
  r.fault_active = p.active.bits;
  r.fault_ever = p.injected_ever;
  ++count_;
}

void PlantLog::write_row(const PlantRow& r) {
  std::fprintf(f_, "%.6f", r.t_s);
  if (has(groups_, LogGroup::kFinger))
    std::fprintf(f_, ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", r.finger_pos_m, r.finger_vel_mps, r.finger_intent,
                 r.distal_pos_m, r.finger_axis_m, r.finger_world_m[0], r.finger_world_m[1], r.finger_world_m[2]);
  if (has(groups_, LogGroup::kCoil))
    std::fprintf(f_, ",%.9g,%.9g,%.9g,%.9g,%.9g", r.coil_cmd_a, r.coil_current_a, r.coil_force_n, r.coil_temp_c, r.coil_i2t_a2s);
  if (has(groups_, LogGroup::kPsd)) std::fprintf(f_, ",%.9g,%.9g", r.psd_err_m[0], r.psd_err_m[1]);
  if (has(groups_, LogGroup::kExo))
    std::fprintf(f_, ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", r.exo_theta_rad[0], r.exo_theta_rad[1], r.exo_omega_radps[0],
                 r.exo_omega_radps[1], r.exo_dac_v[0], r.exo_dac_v[1], r.exo_motor_a[0], r.exo_motor_a[1]);
  if (has(groups_, LogGroup::kPuma)) {
    for (double q : r.puma_q_rad) std::fprintf(f_, ",%.9g", q);
    for (double t : r.puma_tau_nm) std::fprintf(f_, ",%.9g", t);
    for (double x : r.puma_wrist_m) std::fprintf(f_, ",%.9g", x);
  }
  if (has(groups_, LogGroup::kFt)) {
    for (double g : r.grip_force_n) std::fprintf(f_, ",%.9g", g);
    for (double v : r.ft_truth) std::fprintf(f_, ",%.9g", v);
  }
  if (has(groups_, LogGroup::kFaults)) std::fprintf(f_, ",%u,%u", r.fault_active, r.fault_ever);
  std::fputc('\n', f_);
}

void PlantLog::drain(std::size_t max_rows) {
  if (!f_) return;
  for (std::size_t i = 0; i < max_rows && count_ > 0; ++i) {
    write_row(ring_[head_]);
    head_ = (head_ + 1) % kCapacity;
    --count_;
    ++written_;
  }
}

void PlantLog::close() {
  if (!f_) return;
  drain(kCapacity);
  std::fclose(f_);
  f_ = nullptr;
}

}  // namespace exo::sim
