#include "boards/sim/plant/plant.hpp"

#include <cmath>

#include "firmware/rig/rig.hpp"

namespace exo::sim {

const char* to_string(InjectedFault f) {
  switch (f) {
    case InjectedFault::kEncoderGlitch: return "encoder_glitch";
    case InjectedFault::kAdcNoConvert: return "adc_no_convert";
    case InjectedFault::kPsdSaturation: return "psd_saturation";
    case InjectedFault::kDacIgnored: return "dac_ignored";
    case InjectedFault::kFtStuck: return "ft_stuck";
    case InjectedFault::kLinkSilence: return "link_silence";
    case InjectedFault::kArmPowerLoss: return "arm_power_loss";
    case InjectedFault::kCount: break;
  }
  return "?";
}

namespace {
constexpr double kTwoPi = 6.283185307179586;
std::int64_t round_i64(double x) { return static_cast<std::int64_t>(std::llround(x)); }
}  // namespace

void Plant::reset(std::uint64_t seed) {
  rng.reseed(seed);
  tremor_rng.reseed(seed ^ 0x5DEECE66Dull);
  tremor_n_ = 0.0;
  t_s_ = 0.0;
  steps_ = 0;
  exo.s = ExoState{};
  finger.s = FingerState{};
  distal.s = FingerState{};
  coil.s = CoilState{};
  coil.s.temp_c = coil.p.ambient_c;
  puma.s.qd_radps = Vec6{};
  V3 pos;
  double R[9], Jv[18];
  puma.wrist(puma.s.q_rad, pos, R, Jv);
  grip_start_ = pos;
  grip_force_ = V3{};
  grip_vel_prev_ = V3{};
  ft_truth_ = {};
  active = ActiveFaults{};
  injected_ever = 0;
  ao_v_ = {};
  exo_v_ = {};
  coil_cmd_a_ = 0.0;
  coil_force_n_ = 0.0;
  puma_tau_cmd_ = Vec6{};
  arm_power_ = false;
  update_faults();
}

void Plant::update_faults() {
  ActiveFaults a{};
  for (std::size_t i = 0; i < fault_count; ++i) {
    const FaultSpec& f = faults[i];
    // Half a step of slack: the schedule is in seconds, the clock in whole steps.
    const double t = t_s_ + 0.5 * p.step_s;
    const bool on = t >= f.t_s && (f.duration_s <= 0.0 || t < f.t_s + f.duration_s);
    if (!on) continue;
    a.bits |= 1u << static_cast<unsigned>(f.kind);
    switch (f.kind) {
      case InjectedFault::kEncoderGlitch:
        if (f.card == Card::kEnc && f.channel < 2) a.exo_glitch_edges[f.channel] += f.counts;
        if (f.card == Card::kTrc && f.channel < 6) a.puma_glitch_counts[f.channel] += f.counts;
        break;
      case InjectedFault::kPsdSaturation: a.psd_saturated_mask |= 1u << f.channel; break;
      case InjectedFault::kFtStuck: a.ft_no_ready = a.ft_no_ready || f.ft_no_ready; break;
      case InjectedFault::kDacIgnored:
        if (f.card == Card::kTrc) a.trc_ignored_mask |= 1u << f.channel;
        else a.ao_ignored_mask |= 1u << f.channel;
        break;
      default: break;
    }
  }
  if (a.has(InjectedFault::kFtStuck) && !active.has(InjectedFault::kFtStuck)) ft_frozen_ = ft_reading_live();
  active = a;
  injected_ever |= a.bits;
  for (unsigned i = 0; i < 2; ++i) {
    psd[i].forced_saturation = (a.psd_saturated_mask >> i) & 1u;
    psd[i].forced_sign = 1.0;
  }
}

std::array<double, 2> Plant::psd_error_m() const {
  return {finger.s.pos_m - p.coil_radius_m * (exo.s.theta_rad[0] - rig::kExoHomeRad[0]),
          distal.s.pos_m - p.distal_radius_m * (exo.s.theta_rad[1] - rig::kExoHomeRad[1])};
}

void Plant::step() {
  const double dt = p.step_s;

  // Coil: the amplifier follows its command with the L/R lag; the force needs the field.
  coil.step(dt, coil_cmd_a_);
  const auto e = psd_error_m();
  const double mis = std::fabs(e[0]) > std::fabs(e[1]) ? e[0] : e[1];
  coil_force_n_ = coil.force_n(mis);

  // Finger and distal segment, driven by the hand's intent (plus tremor: first-order low-pass of
  // white noise, scaled so that its rms is tremor_force_n).
  if (p.tremor_force_n > 0) {
    if (tremor_for_hz_ != p.tremor_hz || tremor_for_dt_ != dt) {
      tremor_for_hz_ = p.tremor_hz;
      tremor_for_dt_ = dt;
      tremor_a_ = std::exp(-6.283185307179586 * p.tremor_hz * dt);
      tremor_b_ = std::sqrt(1.0 - tremor_a_ * tremor_a_);
    }
    tremor_n_ = tremor_a_ * tremor_n_ + p.tremor_force_n * tremor_b_ * tremor_rng.normal();
  }
  const double f_int = finger_intent.value(t_s_)[0];
  const bool f_mode = finger_intent.force_mode(t_s_);
  finger.step(dt, coil_force_n_ + tremor_n_, f_int, f_mode);
  distal.step(dt, 0.0, distal_intent.value(t_s_)[0], distal_intent.force_mode(t_s_));

  // Exoskeleton: its motors, gravity, and the coil force's reaction on the yoke.
  exo.step(dt, exo_v_, {-coil_force_n_ * p.coil_radius_m, 0.0});

  // PUMA with the hand pulling the grip toward its intended position through the arm impedance.
  V3 pos;
  double R[9], Jv[18];
  puma.wrist(puma.s.q_rad, pos, R, Jv);
  V3 vel{};
  for (unsigned i = 0; i < 6; ++i) {
    vel.x += Jv[i] * puma.s.qd_radps[i];
    vel.y += Jv[6 + i] * puma.s.qd_radps[i];
    vel.z += Jv[12 + i] * puma.s.qd_radps[i];
  }
  const auto want = hand_intent.value(t_s_);
  const auto& h = hand;
  grip_force_ = V3{h.stiffness_npm[0] * (grip_start_.x + want[0] - pos.x) - h.damping_nspm[0] * vel.x -
                       h.mass_kg[0] * (vel.x - grip_vel_prev_.x) / dt,
                   h.stiffness_npm[1] * (grip_start_.y + want[1] - pos.y) - h.damping_nspm[1] * vel.y -
                       h.mass_kg[1] * (vel.y - grip_vel_prev_.y) / dt,
                   h.stiffness_npm[2] * (grip_start_.z + want[2] - pos.z) - h.damping_nspm[2] * vel.z -
                       h.mass_kg[2] * (vel.z - grip_vel_prev_.z) / dt};
  grip_vel_prev_ = vel;
  // The sensor sits between the wrist and the grip: it measures the hand's force in frame 6.
  ft_truth_ = {R[0] * grip_force_.x + R[3] * grip_force_.y + R[6] * grip_force_.z,
               R[1] * grip_force_.x + R[4] * grip_force_.y + R[7] * grip_force_.z,
               R[2] * grip_force_.x + R[5] * grip_force_.y + R[8] * grip_force_.z,
               0.0, 0.0, 0.0};
  Vec6 tau{};
  const Vec6 tau_amp = puma.applied_torque_nm(arm_power_ ? puma_tau_cmd_ : Vec6{});
  for (unsigned i = 0; i < 6; ++i)
    tau[i] = tau_amp[i] + Jv[i] * grip_force_.x + Jv[6 + i] * grip_force_.y + Jv[12 + i] * grip_force_.z;
  puma.step(dt, tau, V3{}, !arm_power_);
  applied_tau_ = tau_amp;

  ++steps_;
  t_s_ = static_cast<double>(steps_) * dt;  // no drift from summing dt
  update_faults();                          // the faults in force from now to the next step
}

void Plant::set_ao_volts(unsigned channel, double v) {
  if (channel >= ao_v_.size()) return;
  ao_v_[channel] = v;
  if (channel == rig::kAoCoil) coil_cmd_a_ = v * rig::kCoilAmpAPerVolt;
  for (unsigned i = 0; i < 2; ++i)
    if (channel == rig::kAoExoMotor[i]) exo_v_[i] = v;
}

void Plant::set_puma_dac(unsigned joint, std::uint16_t code) {
  if (joint >= 6) return;
  puma_tau_cmd_[joint] = (static_cast<double>(code & 0x0FFF) - 2048.0) / rig::kPumaDacCountsPerNm[joint];
}

double Plant::mio_volts(unsigned channel) {
  for (unsigned i = 0; i < 2; ++i)
    if (channel == rig::kMioPsd[i]) return psd[i].volts(psd_error_m()[i], rng);
  if (channel == rig::kMioCoilMonitor) return coil.s.current_a / rig::kCoilMonitorAPerVolt + p.monitor_noise_v * rng.normal();
  return 0.0;
}

std::int64_t Plant::exo_encoder_edges(unsigned ch) const {
  if (ch >= 2) return 0;
  const double motor_rad = (exo.s.theta_rad[ch] - rig::kExoHomeRad[ch]) * exo.p.gear_ratio[ch];
  return round_i64(rig::kExoEncoderSign[ch] * motor_rad / kTwoPi * rig::kExoEncoderCountsPerMotorRev) +
         active.exo_glitch_edges[ch];
}

std::int64_t Plant::puma_encoder_counts(unsigned j) const {
  if (j >= 6) return 0;
  // Inverse of the firmware's conversion (rig.hpp, ROBOT.C order): a_j = (count - offset) *
  // rad_per_count; q6 = a6 - c1 a4 - c2 a5 (joint 5 before its own correction);
  // q5 = a5 - c0 a4; q_j = that + joint offset.
  const Vec6& q = puma.s.q_rad;
  double a[6];
  for (unsigned i = 0; i < 6; ++i) a[i] = q[i] - rig::kPumaJointOffsetRad[i];
  a[4] = a[4] + rig::kPumaWristCoupling[0] * a[3];
  a[5] = a[5] + rig::kPumaWristCoupling[1] * a[3] + rig::kPumaWristCoupling[2] * a[4];
  return round_i64(a[j] / rig::kPumaRadPerCount[j]) + rig::kPumaEncoderOffset[j] + active.puma_glitch_counts[j];
}

std::array<double, 6> Plant::ft_reading_live() {
  std::array<double, 6> r = ft_truth_;
  for (unsigned k = 0; k < 6; ++k) r[k] += p.ft_noise_counts * rig::kFtResolution[k] * rng.normal();
  return r;
}

std::array<double, 6> Plant::ft_reading() {
  if (active.has(InjectedFault::kFtStuck)) return ft_frozen_;
  return ft_reading_live();
}

}  // namespace exo::sim
