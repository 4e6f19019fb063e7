#include "boards/sim/plant/plant.hpp"

#include <bit>
#include <cmath>

#include "boards/sim/plant/pair.hpp"
#include "boards/sim/plant/sincos.hpp"
#include "firmware/core/rounding.hpp"
#include "firmware/core/same_bits.hpp"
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
    case InjectedFault::kMotorReversed: return "motor_reversed";
    case InjectedFault::kEncoderFrozen: return "encoder_frozen";
    case InjectedFault::kAdcStuck: return "adc_stuck";
    case InjectedFault::kCount: break;
  }
  return "?";
}

namespace {
constexpr double kTwoPi = 6.283185307179586;
// round_half_away(exact()) for an approximation y of the value exact() rounds, within tol of it:
// y's own rounding when no half-integer lies within tol of y (then the two are on the same side
// of every one), exact()'s otherwise (also beyond 2^52, for NaN and inf). The same value as
// round_half_away(exact()) for every input; exact() (a division) only near a half-integer.
template <class Exact>
[[gnu::always_inline]] inline std::int64_t round_near(double y, double tol, Exact exact) {
  if (std::fabs(y) < 0x1p52) [[likely]] {
    const auto t = static_cast<std::int64_t>(y);
    const double frac = y - static_cast<double>(t);  // exact
    if (std::fabs(std::fabs(frac) - 0.5) > tol) [[likely]]
      return t + static_cast<std::int64_t>(frac >= 0.5) - static_cast<std::int64_t>(frac <= -0.5);
  }
  return round_half_away(exact());
}
// round_near's tol for a product by a rounded constant in place of a division by one (at most
// two roundings on either side: within 4 2^-53 of each other, relative; 2^-50 leaves room).
[[gnu::always_inline]] inline double reciprocal_tol(double y) { return std::fabs(y) * 0x1p-50; }
constexpr std::array<double, 6> kPumaCountsPerRad{1.0 / rig::kPumaRadPerCount[0], 1.0 / rig::kPumaRadPerCount[1],
                                                  1.0 / rig::kPumaRadPerCount[2], 1.0 / rig::kPumaRadPerCount[3],
                                                  1.0 / rig::kPumaRadPerCount[4], 1.0 / rig::kPumaRadPerCount[5]};
// a == b and c == d element by element (puma.hpp's eq_lanes).
bool same(const Vec6& a, const Vec6& b, const Vec6& c, const Vec6& d) { return all_lanes(eq_lanes(a, b) & eq_lanes(c, d)); }
V3 add(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 sub(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 scale(double k, V3 a) { return {k * a.x, k * a.y, k * a.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
[[gnu::always_inline]] inline V3 rot(const double R[9], V3 v) {
  return {R[0] * v.x + R[1] * v.y + R[2] * v.z, R[3] * v.x + R[4] * v.y + R[5] * v.z,
          R[6] * v.x + R[7] * v.y + R[8] * v.z};
}
V3 rot_t(const double R[9], V3 v) {
  return {R[0] * v.x + R[3] * v.y + R[6] * v.z, R[1] * v.x + R[4] * v.y + R[7] * v.z,
          R[2] * v.x + R[5] * v.y + R[8] * v.z};
}
}  // namespace

[[gnu::always_inline]] inline void Plant::arc_point(SinCos t, V3& point, V3& tangent) const {
  const double r = p.coil_radius_m;
  const double ca = t.cos, sa = t.sin;
  const double* E = R6E_;  // the arc lies in the xy plane of frame E
  // point = (p6 + knuckle) + r (E_x ca + E_y sa), tangent = E_y ca - E_x sa: x and y in lanes 0
  // and 1 (GCC's vector extension), each lane the same operations in the same order as its
  // scalar z. The pairs {ca, ca} and {sa, sa} from the two registers t arrives in (GCC's own
  // code stored them and read them back as one 16-byte pair: a store-forwarding stall).
  const D2 c2 = {ca, ca}, s2 = {sa, sa}, r2 = {r, r};
  const D2 ex = {E[0], E[3]}, ey = {E[1], E[4]};
  const D2 base = D2{p6_.x, p6_.y} + D2{knuckle_r_.x, knuckle_r_.y};
  const D2 pxy = base + r2 * (ex * c2 + ey * s2);
  const D2 txy = ey * c2 - ex * s2;
  point = V3{pxy[0], pxy[1], (p6_.z + knuckle_r_.z) + r * (E[6] * ca + E[7] * sa)};
  tangent = V3{txy[0], txy[1], E[7] * ca - E[6] * sa};
}

void Plant::chain_point(double arc_m, V3& point, V3& tangent) const {
  arc_point(sin_cos(arc_m / p.coil_radius_m), point, tangent);
}

void Plant::flange_frames() {
  const double* E = p.mount.rot_6e.data();
  // Frame E's x and y axes only (the arc's plane: arc_point reads no other column).
#pragma GCC unroll 3
  for (int r = 0; r < 3; ++r)
#pragma GCC unroll 2
    for (int c = 0; c < 2; ++c) R6E_[r * 3 + c] = R6_[r * 3] * E[c] + R6_[r * 3 + 1] * E[3 + c] + R6_[r * 3 + 2] * E[6 + c];
  knuckle_r_ = rot(R6_, p.mount.knuckle_in_6_m);
}

V3 Plant::finger_world_m() const {
  V3 w, t;
  chain_point(finger.s.pos_m, w, t);
  return w;
}

V3 Plant::yoke_world_m() const {
  V3 w, t;
  chain_point(p.coil_radius_m * (exo.s.theta_rad[0] - rig::kExoHomeRad[0]), w, t);
  return w;
}

double Plant::finger_axis_m() const { return dot(axis_w_, sub(finger_world_m(), origin_w_)); }

void Plant::reset(std::uint64_t seed) {
  rng.reseed(seed);
  tremor_rng.reseed(seed ^ 0x5DEECE66Dull);
  pot_rng.reseed(seed ^ 0x9E3779B97F4A7C15ull);
  tremor_n_ = 0.0;
  t_s_ = 0.0;
  steps_ = 0;
  carried_ = CarriedIntents{};
  exo.s = ExoState{};
  finger.s = FingerState{};
  distal.s = FingerState{};
  coil.s = CoilState{};
  coil.s.temp_c = coil.p.ambient_c;
  puma.s.qd_radps = Vec6{};
  puma.wrist(puma.s.q_rad, p6_, R6_, Jv_, Jw_);
  flange_frames();
  grip_start_ = p6_;
  chain_point(0.0, origin_w_, axis_w_);  // the rendered axis: home tangent at the start pose
  const double every = std::round(p.arm_step_s / p.step_s);
  arm_every_ = every >= 1.0 ? static_cast<unsigned>(every) : 1u;
  arm_sub_ = 0;
  flange_valid_ = false;  // the first step takes the flange and the hand's force from this state
  have_base_vel_ = false;
  base_vel_prev_ = V3{};
  base_acc_ = 0.0;
  muscle_n_ = sum_muscle_n_ = sum_coil_n_ = 0.0;
  grip_force_ = V3{};
  grip_vel_prev_ = V3{};
  ft_stepped_ = false;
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

// Inline in step() (it runs every plant step): none scheduled and none in force is the common
// case, where nothing changes but the PSDs' flags. (active.bits == 0 means all of active is zero:
// each field is set with its kind's bit.)
[[gnu::always_inline]] inline void Plant::update_faults() {
  if (fault_count == 0 && active.bits == 0) [[likely]] {
    clear_psd_flags();
    return;
  }
  apply_faults();
}

std::array<double, 2> Plant::exo_motor_v() const {
  std::array<double, 2> v = exo_v_;
  for (unsigned i = 0; i < 2; ++i)
    if ((active.motor_reversed_mask >> i) & 1u) v[i] = -v[i];
  return v;
}

void Plant::clear_psd_flags() {
  for (Psd& s : psd) {
    s.forced_saturation = false;
    s.forced_sign = 1.0;
  }
}

void Plant::apply_faults() {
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
      case InjectedFault::kMotorReversed: a.motor_reversed_mask |= 1u << f.channel; break;
      case InjectedFault::kFtStuck: a.ft_no_ready = a.ft_no_ready || f.ft_no_ready; break;
      case InjectedFault::kDacIgnored:
        if (f.card == Card::kTrc) a.trc_ignored_mask |= 1u << f.channel;
        else a.ao_ignored_mask |= 1u << f.channel;
        break;
      case InjectedFault::kEncoderFrozen:
        if (f.card == Card::kEnc && f.channel < 2) a.exo_frozen_mask |= 1u << f.channel;
        if (f.card == Card::kTrc && f.channel < 6) a.puma_frozen_mask |= 1u << f.channel;
        break;
      case InjectedFault::kAdcStuck:
        if (f.channel < mio_stuck_v_.size()) a.mio_stuck_mask |= 1u << f.channel;
        break;
      default: break;
    }
  }
  if (a.has(InjectedFault::kFtStuck) && !active.has(InjectedFault::kFtStuck)) ft_frozen_ = ft_reading_live();
  // A freeze keeps the value the sensor showed when it began (glitches in force then included).
  // (Each loop only when something begins now: this runs every plant step.)
  if (const std::uint32_t begins = a.exo_frozen_mask & ~active.exo_frozen_mask; begins != 0)
    for (unsigned ch = 0; ch < 2; ++ch)
      if ((begins >> ch) & 1u) exo_frozen_edges_[ch] = exo_encoder_edges(ch);
  if (const std::uint32_t begins = a.puma_frozen_mask & ~active.puma_frozen_mask; begins != 0)
    for (unsigned j = 0; j < 6; ++j)
      if ((begins >> j) & 1u) puma_frozen_counts_[j] = puma_encoder_counts(j);
  if (const std::uint32_t begins = a.mio_stuck_mask & ~active.mio_stuck_mask; begins != 0)
    for (unsigned ch = 0; ch < mio_stuck_v_.size(); ++ch)
      if ((begins >> ch) & 1u) mio_stuck_v_[ch] = mio_live_volts(ch);
  active = a;
  injected_ever |= a.bits;
  for (unsigned i = 0; i < 2; ++i) {
    psd[i].forced_saturation = (a.psd_saturated_mask >> i) & 1u;
    psd[i].forced_sign = 1.0;
  }
}

[[gnu::always_inline]] inline double Plant::psd_error_of_m(unsigned i) const {
  return i == 0 ? finger.s.pos_m - p.coil_radius_m * (exo.s.theta_rad[0] - rig::kExoHomeRad[0])
                : distal.s.pos_m - p.distal_radius_m * (exo.s.theta_rad[1] - rig::kExoHomeRad[1]);
}

std::array<double, 2> Plant::psd_error_m() const { return {psd_error_of_m(0), psd_error_of_m(1)}; }

void Plant::refresh_flange() {
  const Vec6& q = puma.s.q_rad;
  puma.wrist(q, p6_, R6_, Jv_, Jw_);
  flange_frames();
  // (Each element read alone: the wrist stored them one by one.)
#pragma GCC unroll 6
  for (unsigned i = 0; i < 6; ++i) {
    jv_xy_[i] = D2{Jv_[i], Jv_[6 + i]};
    jw_xy_[i] = D2{Jw_[i], Jw_[6 + i]};
  }
  kin_q_ = q;
  kin_p6_ = p6_;
  flange_age_ = 0;
  flange_motion(static_cast<double>(arm_every_) * p.step_s);
}

void Plant::advance_flange() {
  // p6 = p6(q_kin) + Jv(q_kin) (q - q_kin): first order in the joints' motion since.
  const Vec6& q = puma.s.q_rad;
  V3 d{};
#pragma GCC unroll 6
  for (unsigned i = 0; i < 6; ++i) {
    const double dq = q[i] - kin_q_[i];
    d.x += Jv_[i] * dq;
    d.y += Jv_[6 + i] * dq;
    d.z += Jv_[12 + i] * dq;
  }
  p6_ = add(kin_p6_, d);
  ++flange_age_;
  flange_motion(static_cast<double>(arm_every_) * p.step_s);
}

void Plant::flange_motion(double dt_arm) {
  // chain_point's trig at the coil (the finger's arc) and at the yoke, both in one vector.
  const double r = p.coil_radius_m;
  SinCos coil_sc, yoke_sc;
  sin_cos2(finger.s.pos_m / r, r * (exo.s.theta_rad[0] - rig::kExoHomeRad[0]) / r, coil_sc, yoke_sc);
  const auto want = hand_intent.sample(t_s_).value;  // value(t_s_), inline where the segment holds it
  const Vec6& qd = puma.s.qd_radps;
  flange_q_ = puma.s.q_rad;
  flange_qd_ = qd;
  flange_valid_ = true;
  V3 coil_w, yoke_w, yoke_t;
  arc_point(coil_sc, coil_w, coil_t_);
  arc_point(yoke_sc, yoke_w, yoke_t);
  yoke_r_ = sub(yoke_w, p6_);
  // The flange's velocity and angular velocity: Jv qd, Jw qd, each row's sum over the joints in
  // their order; x and y in lanes 0 and 1 of the columns' pairs.
  D2 vel_xy{}, omega_xy{};
  double vel_z = 0.0, omega_z = 0.0;
#pragma GCC unroll 6
  for (unsigned i = 0; i < 6; ++i) {
    const D2 qd2 = {qd[i], qd[i]};
    vel_xy += jv_xy_[i] * qd2;
    vel_z += Jv_[12 + i] * qd[i];
    omega_xy += jw_xy_[i] * qd2;
    omega_z += Jw_[12 + i] * qd[i];
  }
  const V3 vel{vel_xy[0], vel_xy[1], vel_z}, omega{omega_xy[0], omega_xy[1], omega_z};
  // The finger's coordinate is relative to the hand: the hand's acceleration under the coil,
  // along the arc, is an inertial force -m a on it (the point fixed to the hand, by difference
  // over the arm's last step).
  const V3 base_vel = add(vel, cross(omega, sub(coil_w, p6_)));
  base_acc_ = have_base_vel_ ? dot(sub(base_vel, base_vel_prev_), coil_t_) / dt_arm : 0.0;
  base_vel_prev_ = base_vel;
  have_base_vel_ = true;
  // The hand pulls the grip toward its intended position (want) through the arm impedance.
  const auto& h = hand;
  grip_force_ = V3{h.stiffness_npm[0] * (grip_start_.x + want[0] - p6_.x) - h.damping_nspm[0] * vel.x -
                       h.mass_kg[0] * (vel.x - grip_vel_prev_.x) / dt_arm,
                   h.stiffness_npm[1] * (grip_start_.y + want[1] - p6_.y) - h.damping_nspm[1] * vel.y -
                       h.mass_kg[1] * (vel.y - grip_vel_prev_.y) / dt_arm,
                   h.stiffness_npm[2] * (grip_start_.z + want[2] - p6_.z) - h.damping_nspm[2] * vel.z -
                       h.mass_kg[2] * (vel.z - grip_vel_prev_.z) / dt_arm};
  grip_vel_prev_ = vel;
}

void Plant::step_arm() {
  // The forces on the flange over the plant steps since the last arm step, as their mean: the
  // hand's pull (held over the arm's step, explicit), the muscles' reaction on the palm (at the
  // knuckle) and the coil's reaction on the magnets (through the linkage, not the sensor).
  // As one wrench on link 6 at the flange's origin: tau = tau_amp + Jv^T F + Jw^T G (the
  // muscles' and the coil's reactions are both along the arc's tangent at the coil).
  const double n = static_cast<double>(arm_sub_);
  const double muscle = -sum_muscle_n_ / n, coil_n = -sum_coil_n_ / n;
  const V3 F = add(grip_force_, scale(muscle + coil_n, coil_t_));
  const V3 G = cross(add(scale(muscle, knuckle_r_), scale(coil_n, yoke_r_)), coil_t_);
  Vec6 tau{};
  const Vec6 tau_amp = puma.applied_torque_nm(arm_power_ ? puma_tau_cmd_ : Vec6{});
#pragma GCC unroll 6
  for (unsigned i = 0; i < 6; ++i)
    tau[i] = tau_amp[i] + (Jv_[i] * F.x + Jv_[6 + i] * F.y + Jv_[12 + i] * F.z) +
             (Jw_[i] * G.x + Jw_[6 + i] * G.y + Jw_[12 + i] * G.z);
  puma.step(n * p.step_s, tau, V3{}, !arm_power_);
  applied_tau_ = tau_amp;
  arm_sub_ = 0;
  sum_muscle_n_ = sum_coil_n_ = 0.0;
  if (flange_age_ + 1 >= p.flange_every) refresh_flange();
  else advance_flange();
}

std::array<double, 6> Plant::ft_truth() const {
  // The palm on the grip carries the arm's pull and the muscles' reaction (at the knuckle): the
  // sensor between the flange and the grip measures both, in frame 6, moments about its origin.
  // Of the last step's state, computed when read (zero before the first step).
  if (!ft_stepped_) return {};
  const V3 palm_f = scale(-muscle_n_, coil_t_);
  const V3 ft_f = rot_t(R6_, add(grip_force_, palm_f));
  const V3 ft_m = rot_t(R6_, cross(knuckle_r_, palm_f));
  return {ft_f.x, ft_f.y, ft_f.z, ft_m.x, ft_m.y, ft_m.z};
}

void Plant::step() { steps(1); }

void Plant::steps(std::uint64_t n) {
  if (n == 0) return;
  // The flange as of the arm's last step (again if someone set the arm's state since the last
  // call: within this one only step_arm moves the arm, and it refreshes the flange itself).
  if (!flange_valid_ || !same(puma.s.q_rad, flange_q_, puma.s.qd_radps, flange_qd_)) refresh_flange();
  // The exact steps' coefficients of p.step_s and the parameters (they cannot change within the
  // call either).
  const double dt = p.step_s;
  coil.prepare(dt, coil_cmd_a_);
  finger.prepare(dt);
  distal.prepare(dt);
  if (p.tremor_force_n > 0 && (tremor_for_hz_ != p.tremor_hz || tremor_for_dt_ != dt)) {
    tremor_for_hz_ = p.tremor_hz;
    tremor_for_dt_ = dt;
    tremor_a_ = std::exp(-6.283185307179586 * p.tremor_hz * dt);
    tremor_b_ = std::sqrt(1.0 - tremor_a_ * tremor_a_);
  }
  // No fault scheduled and none in force: update_faults would only clear the PSDs' flags after
  // each step, and nothing else sets them within the call.
  const bool any_faults = fault_count != 0 || active.bits != 0;
  if (!any_faults) {
    clear_psd_flags();
    exo.prepare(exo_motor_v());
  }
  const bool tremor_on = p.tremor_force_n > 0;
  const double tremor_scale = p.tremor_force_n * tremor_b_;  // as (F b) w in the step's F b w
  // The intents one step ahead (they depend on the time alone): each step samples its
  // successor's while it runs, so their line and sine, a long chain of latency, overlap a whole step.
  // (The first step's: what the last call's last step sampled for now, while the scripts are the
  // ones it sampled.)
  const std::uint64_t t_bits = std::bit_cast<std::uint64_t>(t_s_);
  const std::uint64_t finger_stamp = finger_intent.stamp(), distal_stamp = distal_intent.stamp();
  FastIntents in = carried_.in;
  if (!carried_.valid || carried_.t_bits != t_bits || carried_.finger_stamp != finger_stamp ||
      carried_.distal_stamp != distal_stamp)
    in = {finger_intent.sample(t_s_), distal_intent.sample(t_s_)};
  // The times the steps sample them at (fast_step's t_next), first and last: where one segment
  // holds them all, each sample without the segment's lookup (IntentScript::run).
  const double t_first = static_cast<double>(steps_ + 1) * dt;
  const double t_last = static_cast<double>(steps_ + static_cast<std::int64_t>(n)) * dt;
  const FastRuns runs{finger_intent.run(t_first, t_last), distal_intent.run(t_first, t_last)};
  ft_stepped_ = true;  // (nothing reads it within a step before the step's end)
  for (std::uint64_t k = 0; k < n; ++k) fast_step(any_faults, tremor_on, tremor_scale, runs, in);
  carried_ = {in, std::bit_cast<std::uint64_t>(t_s_), finger_stamp, distal_stamp, true};
}

[[gnu::always_inline]] inline void Plant::fast_step(bool any_faults, bool tremor_on, double tremor_scale,
                                                     const FastRuns& runs, FastIntents& in) {
  const double dt = p.step_s;
  const auto f_int = in.finger, d_int = in.distal;
  // The next step's, at its time (t_s_ below after ++steps_).
  const double t_next = static_cast<double>(steps_ + 1) * dt;
  in = {runs.finger.whole ? finger_intent.at(runs.finger, t_next) : finger_intent.sample(t_next),
        runs.distal.whole ? distal_intent.at(runs.distal, t_next) : distal_intent.sample(t_next)};

  // Coil: the amplifier follows its command with the L/R lag; the force needs the field.
  coil.advance(dt);
  const auto e = psd_error_m();
  const double e0 = std::fabs(e[0]), e1 = std::fabs(e[1]);
  coil_force_n_ = coil.prepared_force_n(e0 > e1 ? e0 : e1);  // the larger misalignment (its size)

  // Finger and distal segment, driven by the hand's intent (plus tremor: first-order low-pass of
  // white noise, scaled so that its rms is tremor_force_n).
  if (tremor_on) tremor_n_ = tremor_a_ * tremor_n_ + tremor_scale * tremor_rng.normal();
  // The muscles' push (tremor included) at the start of the step; its reaction is on the palm.
  muscle_n_ = finger.muscle_force_n(f_int.value[0], f_int.force_mode) + tremor_n_;
  finger.advance(coil_force_n_ + tremor_n_ - finger.p.mass_kg * base_acc_, f_int.value[0], f_int.force_mode);
  distal.advance(0.0, d_int.value[0], d_int.force_mode);

  // Exoskeleton: its motors (a reversed motor's leads drive it the other way), gravity (once per
  // arm step: the angles move by a few mrad in it), and the coil force's reaction on the yoke.
  if (any_faults) exo.prepare(exo_motor_v());  // a reversal may begin or end at any step
  if (arm_sub_ == 0) exo_gravity_nm_ = exo.gravity_nm();
  exo.advance(dt, {-coil_force_n_ * p.coil_radius_m, 0.0}, exo_gravity_nm_);
  sum_muscle_n_ += muscle_n_;
  sum_coil_n_ += coil_force_n_;

  ++steps_;
  t_s_ = t_next;  // steps_ dt: no drift from summing dt
  if (++arm_sub_ >= arm_every_) step_arm();  // the PUMA with the hand on its grip
  if (any_faults) apply_faults();  // the faults in force from now to the next step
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
  if (channel < mio_stuck_v_.size() && ((active.mio_stuck_mask >> channel) & 1u)) return mio_stuck_v_[channel];
  return mio_live_volts(channel);
}

double Plant::mio_live_volts(unsigned channel) {
  // Each PSD from its own misalignment alone (GCC stored psd_error_m()'s pair and read the
  // element back by the index, and indexed psd by it).
  if (channel == rig::kMioPsd[0]) return psd[0].volts(psd_error_of_m(0), rng);
  if (channel == rig::kMioPsd[1]) return psd[1].volts(psd_error_of_m(1), rng);
  if (channel == rig::kMioCoilMonitor) return coil.s.current_a / rig::kCoilMonitorAPerVolt + p.monitor_noise_v * rng.normal();
  return 0.0;
}

std::int64_t Plant::exo_encoder_edges(unsigned ch) const {
  if (ch >= 2) return 0;
  if ((active.exo_frozen_mask >> ch) & 1u) return exo_frozen_edges_[ch];
  const double motor_rad = (exo.s.theta_rad[ch] - rig::kExoHomeRad[ch]) * exo.p.gear_ratio[ch];
  const double signed_rad = rig::kExoEncoderSign[ch] * motor_rad;
  // The edges, (signed_rad / 2 pi) counts rounded, by one product with counts / 2 pi (round_near:
  // the quotient only near a half edge).
  constexpr double kEdgesPerRad = rig::kExoEncoderCountsPerMotorRev / kTwoPi;
  const double approx = signed_rad * kEdgesPerRad;
  return round_near(approx, reciprocal_tol(approx),
                    [&] { return signed_rad / kTwoPi * rig::kExoEncoderCountsPerMotorRev; }) +
         active.exo_glitch_edges[ch];
}

double Plant::puma_pot_volts(unsigned j) {
  if (j >= 6) return 0.0;
  return rig::pot_volts(j, puma.s.q_rad[j]) + rig::kPumaPotNoiseV * pot_rng.normal();
}

std::int64_t Plant::puma_encoder_counts(unsigned j) const {
  if (j >= 6) return 0;
  // puma_encoder_counts_all's memo and fill_counts, for joint j alone.
  if (!counts_valid_ || !same_bits(puma.s.q_rad, counts_q_)) [[unlikely]] {
    std::array<std::int64_t, 6> c;
    refresh_counts(c);
  }
  if ((active.puma_frozen_mask >> j) & 1u) return puma_frozen_counts_[j];
  return live_counts_[j] + active.puma_glitch_counts[j];
}

void Plant::fill_counts(std::array<std::int64_t, 6>& counts) const {
#pragma GCC unroll 6
  for (unsigned j = 0; j < 6; ++j) counts[j] = live_counts_[j] + active.puma_glitch_counts[j];
  if (const std::uint32_t frozen = active.puma_frozen_mask; frozen != 0) [[unlikely]]
    for (unsigned j = 0; j < 6; ++j)
      if ((frozen >> j) & 1u) counts[j] = puma_frozen_counts_[j];
}

void Plant::refresh_counts(std::array<std::int64_t, 6>& counts) const {
  // Inverse of the firmware's conversion (rig.hpp, ROBOT.C order): a_j = (count - offset) *
  // rad_per_count; q6 = a6 - c1 a4 - c2 a5 (joint 5 before its own correction);
  // q5 = a5 - c0 a4; q_j = that + joint offset.
  const Vec6& q = puma.s.q_rad;
  double a[6];
  for (unsigned i = 0; i < 6; ++i) a[i] = q[i] - rig::kPumaJointOffsetRad[i];
  a[4] = a[4] + rig::kPumaWristCoupling[0] * a[3];
  a[5] = a[5] + rig::kPumaWristCoupling[1] * a[3] + rig::kPumaWristCoupling[2] * a[4];
  // a_j / rad_per_count rounded, by the product with counts per radian (round_near: the quotient
  // only near a half count).
  for (unsigned j = 0; j < 6; ++j) {
    const double approx = a[j] * kPumaCountsPerRad[j];
    live_counts_[j] = round_near(approx, reciprocal_tol(approx), [&] { return a[j] / rig::kPumaRadPerCount[j]; }) +
                      rig::kPumaEncoderOffset[j];
  }
  counts_q_ = q;
  counts_valid_ = true;
  fill_counts(counts);
}

void Plant::puma_encoder_counts_all(std::array<std::int64_t, 6>& counts) const {
  // The TRC004 samples all six at each counter read (six a PUMA read) and the arm moves once per
  // arm step: the live counts are recomputed only when the joint angles differ from the last call's.
  // (Bit for bit: equal bits give equal counts; a -0.0 for a 0.0 only recomputes.)
  if (!counts_valid_ || !same_bits(puma.s.q_rad, counts_q_)) return refresh_counts(counts);
  fill_counts(counts);
}

std::array<double, 6> Plant::ft_reading_live() {
  std::array<double, 6> r = ft_truth();
  for (unsigned k = 0; k < 6; ++k) r[k] += p.ft_noise_counts * rig::kFtResolution[k] * rng.normal();
  return r;
}

std::array<double, 6> Plant::ft_reading() {
  if (active.has(InjectedFault::kFtStuck)) return ft_frozen_;
  return ft_reading_live();
}

}  // namespace exo::sim
