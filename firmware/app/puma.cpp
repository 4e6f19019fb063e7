#include "firmware/app/puma.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "firmware/control/admission.hpp"
#include "firmware/control/all_finite.hpp"
#include "firmware/rig/rig.hpp"

namespace exo::app {

namespace {
namespace cp = control::puma;

cp::Vec6 joints(const SensorFrame& s) { return Eigen::Map<const cp::Vec6>(s.puma_q_rad.data()); }

const cp::Vec3 kRigToolSpeed = Eigen::Map<const cp::Vec3>(rig::kPumaToolSpeedLimitMps.data());

// The speed limit of an admittance configuration, capped per axis by the rig's.
bool cap_speed(cp::AdmittanceConfig& cfg) {
  const cp::Vec3 v = cfg.velocity_max_mps.cwiseMin(kRigToolSpeed).cwiseMax(cp::Vec3::Zero());
  const bool capped = !(v == cfg.velocity_max_mps);
  cfg.velocity_max_mps = control::all_finite(v) ? v : kRigToolSpeed;
  return capped;
}

constexpr cp::JointLimits kRigJointLimits{rig::kPumaJointMinRad, rig::kPumaJointMaxRad};

// The rig's limits (firmware/rig/rig.hpp) replace the model's defaults: the rig module is the
// one place for hardware figures.
void apply_rig_limits(PumaApp& p) {
  cp::CtConfig cfg = p.loop.controller().config();
  cfg.torque_max_nm = Eigen::Map<const cp::Vec6>(rig::kPumaTorqueLimitNm.data());
  cfg.velocity_max_radps = Eigen::Map<const cp::Vec6>(rig::kPumaVelocityLimitRadS.data());
  p.loop.controller() = cp::ComputedTorque(cfg);
  p.loop.set_limits(kRigJointLimits);
  if (cap_speed(p.loop.admittance().config())) p.speeds_capped.inc();
  p.configured = true;
}

bool within_rig_limits(const cp::Vec6& q) { return cp::within_limits(q, kRigJointLimits); }

void write_torque(const cp::PumaLoopOutput& out, ActuatorFrame& a) {
  static_assert(sizeof a.puma_torque_nm == sizeof(double) * 6);
  std::memcpy(a.puma_torque_nm.data(), out.tau_nm.data(), sizeof a.puma_torque_nm);  // the six as they are
  a.arm_power_enable = true;
}
}  // namespace

void PumaApp::configure(const cp::AdmittanceConfig& cfg) {
  base = cfg;
  if (cap_speed(base)) speeds_capped.inc();
  loop.admittance().config() = base;
}

cp::AdmittanceConfig admittance_for_mass(const control::MassParams& m, const cp::AdmittanceConfig& b, bool* mass_raised,
                                         bool* speed_capped) {
  cp::AdmittanceConfig cfg = b;
  switch (m.mode) {
    case control::MassMode::kVelocity: cfg.mode = cp::AdmittanceMode::kVelocity; break;
    case control::MassMode::kPosition: cfg.mode = cp::AdmittanceMode::kPosition; break;
    case control::MassMode::kDualLoop: cfg.mode = cp::AdmittanceMode::kPositionDualLoop; break;
    case control::MassMode::kAcceleration:
    case control::MassMode::kCount: cfg.mode = cp::AdmittanceMode::kAcceleration; break;
  }
  // validate() bounded these; non-finite values keep the base's.
  if (std::isfinite(m.rate_b_nspm) && m.rate_b_nspm >= control::SceneLimits::kMinRateDampingNspm)
    cfg.damping_n_s_per_m = cp::Vec3::Constant(m.rate_b_nspm);
  if (std::isfinite(m.k_npm) && m.k_npm >= control::SceneLimits::kMinPositionStiffnessNpm)
    cfg.stiffness_n_per_m = cp::Vec3::Constant(m.k_npm);
  if (std::isfinite(m.force_divider) && m.force_divider >= 1.0 && m.force_divider <= control::SceneLimits::kMaxForceDivider)
    cfg.force_divider = static_cast<int>(m.force_divider);
  // validate() and admission bounded every field; this is the last line for a scene that skipped
  // admission (test scenarios): a lighter mass would ask for accelerations the arm cannot follow.
  const bool light = !(m.mass_kg >= control::kMinAdmittanceMassKg);
  if (mass_raised) *mass_raised = light;
  cfg.mass_kg = cp::Vec3::Constant(light ? control::kMinAdmittanceMassKg : m.mass_kg);
  cfg.mass_damping_n_s_per_m = cp::Vec3::Constant(std::isfinite(m.b_nspm) ? std::max(0.0, m.b_nspm) : 0.0);
  cfg.gravity_z_mps2 = std::isfinite(m.gravity_mps2) ? m.gravity_mps2 : 0.0;
  cfg.velocity_max_mps = cp::Vec3::Constant(m.max_speed_mps);
  const bool capped = cap_speed(cfg);
  if (speed_capped) *speed_capped = capped;
  cfg.wall_count = 0;
  const cp::Vec3 n(m.wall_nx, m.wall_ny, m.wall_nz);
  if (m.has_wall() && control::all_finite(n) && n.norm() > 0.5 && std::isfinite(m.wall_offset_m)) {
    cp::Wall& w = cfg.walls[0];
    w = cp::Wall{};
    w.normal = n.normalized();
    w.offset_m = m.wall_offset_m;
    w.reaction = m.wall_k_npm > 0.0;
    w.k_n_per_m = m.wall_k_npm;
    w.b_n_s_per_m = 0.0;
    cfg.wall_count = 1;
  }
  // Rotation (eq. 3.5): a body lighter than the limit is refused by validate(); here only
  // finite, positive values turn it on, and the rig caps its speed.
  cfg.rotation = std::isfinite(m.inertia_kgm2) && m.inertia_kgm2 >= control::SceneLimits::kMinInertiaKgm2;
  if (cfg.rotation) {
    cfg.inertia_kgm2 = cp::Vec3::Constant(m.inertia_kgm2);
    cfg.angular_damping_nm_s_per_rad = std::isfinite(m.angular_b_nms) ? std::max(0.0, m.angular_b_nms) : 0.0;
    const double w = std::isfinite(m.max_angular_speed_radps) ? std::max(0.0, m.max_angular_speed_radps) : 0.0;
    cfg.angular_velocity_max_radps = std::min(w, rig::kPumaToolAngularSpeedLimitRadS);
    if (speed_capped && w > rig::kPumaToolAngularSpeedLimitRadS) *speed_capped = true;
  }
  return cfg;
}

void puma_follow_scene(PumaApp& p, const control::Scene* scene, std::uint32_t generation) {
  if (p.scene_followed && generation == p.scene_generation) return;
  p.scene_followed = true;
  p.scene_generation = generation;
  cp::AdmittanceConfig cfg = p.base;
  for (std::size_t i = 0; scene && i < scene->count && i < scene->prims.size(); ++i) {
    if (scene->prims[i].kind != control::PrimitiveKind::kMass) continue;
    bool raised = false, capped = false;
    cfg = admittance_for_mass(scene->prims[i].mass, p.base, &raised, &capped);
    p.scene_masses.inc();
    if (raised) p.masses_raised.inc();
    if (capped) p.speeds_capped.inc();
    break;  // the first mass primitive: the PUMA carries one object
  }
  cap_speed(cfg);
  p.loop.reconfigure_admittance(cfg);
}

PumaMode puma_next_mode(PumaMode current, const PumaModeInputs& in) {
  if ((current == PumaMode::kBraked || in.power_lost) && in.state == SupervisorState::kSafeStop) return PumaMode::kBraked;
  if (!in.arm_power_on && !in.power_seen_on && in.pose_valid) return PumaMode::kUnpowered;
  // An out-of-range pose latches kPumaLimit this period: SAFE_STOP holds.
  if (in.state != SupervisorState::kActive || !in.pose_in_range) return PumaMode::kHold;
  return in.circle ? PumaMode::kCircle : PumaMode::kAdmittance;
}

namespace {

// a.arm_power_enable on entry is what the previous period wrote. Power asked for, seen on, and
// then reported off rig::kPumaPowerOffReads times in a row: the arm lost it (e-stop, amplifier
// trip). Latched: the arm is not under control, and its reference must not run on. Power that
// never came on (the arm switched off: an exoskeleton-only session) is not a fault; the glue
// keeps its hold at the measured pose meanwhile (kUnpowered). True when it latched now.
bool watch_arm_power(PumaApp& p, const SensorFrame& s, const ActuatorFrame& a, Supervisor& sup) {
  if (!a.arm_power_enable) {
    p.power_seen_on = false;
    p.power_off_streak = 0;
    return false;
  }
  if (s.arm_power_on) {
    p.power_seen_on = true;
    p.power_off_streak = 0;
    return false;
  }
  p.power_off_reads.inc();
  if (p.power_seen_on && ++p.power_off_streak >= rig::kPumaPowerOffReads) {
    sup.report(Fault::kPumaPowerLost);
    return true;
  }
  return false;
}

bool holds(PumaMode m) { return m == PumaMode::kHold || m == PumaMode::kUnpowered; }

// The outputs' checks shared by the active modes.
void watch_active_output(PumaApp& p, Supervisor& sup) {
  if (p.last.overspeed) {
    p.overspeed_faults.inc();
    sup.report(Fault::kPumaLimit);
  }
  if (p.last.saturated) p.saturations.inc();
}

void run_circle(PumaApp& p, const cp::Vec6& q, double dt, Supervisor& sup) {
  // Trajectory mode: no hand in the loop, joint-space tracking of the circle.
  cp::JointRef ref;
  if (p.circle.advance(dt, p.loop.limits(), ref) != cp::KinFault::kNone) p.kin_faults.inc();
  p.tracking_error_m = (p.tool_pos_m - p.circle.target(p.circle.time_s()).x).norm();
  if (p.circle.time_s() >= PumaApp::kCircleSettleS) {
    p.circle_sq_sum_m2 += p.tracking_error_m * p.tracking_error_m;
    p.circle_max_m = std::max(p.circle_max_m, p.tracking_error_m);
    ++p.circle_samples;
  }
  p.last = p.loop.track(ref, q, dt);
  watch_active_output(p, sup);
}

void run_admittance(PumaApp& p, const SensorFrame& s, const cp::Vec6& q, double dt, Supervisor& sup) {
  p.last = p.loop.step(q, s.ft, s.ft_valid, dt);
  if (p.last.ft_fault) {
    p.ft_faults.inc();
    if (++p.ft_bad_streak >= 3) sup.report(Fault::kFtSensor);
  } else {
    p.ft_bad_streak = 0;
  }
  // A target the arm cannot take (out of reach, joint limit, near a singularity) is refused:
  // counted, and the loop holds the last reachable reference at rest. Not latched: the arm is
  // under control, only the hand's push is not followed (e.g. at the workspace edge).
  if (p.last.kin != cp::KinFault::kNone) p.kin_faults.inc();
  watch_active_output(p, sup);
}

}  // namespace

void puma_control(PumaApp& p, const SensorFrame& s, Supervisor& sup, ActuatorFrame& a, std::uint64_t now_ns) {
  if (!p.configured) apply_rig_limits(p);
  const double dt = p.have_last && now_ns > p.last_ns ? static_cast<double>(now_ns - p.last_ns) * 1e-9 : 3e-3;
  p.last_ns = now_ns;
  p.have_last = true;
  PumaModeInputs in;
  const cp::Vec6 q = joints(s);
  // a.arm_power_enable on entry: what the previous period asked for.
  const bool armed = s.arm_power_on && a.arm_power_enable && p.mode != PumaMode::kBraked;
  // The watches share the loop's memo of q's trig terms, frames, M and g (one evaluation per period).
  watch_puma_response(p.response, q, s.puma_read_ns, armed, sup, p.loop.memo());
  // a.puma_torque_nm on entry: the torques written last period, held by the DACs since.
  watch_puma_residual(p.residual, q, s.puma_read_ns, Eigen::Map<const cp::Vec6>(a.puma_torque_nm.data()), s.ft,
                      s.ft_valid, p.loop.ft().config().R_6s, armed, sup, p.loop.memo());
  watch_puma_pot(p.pot, q, s.puma_pot_joint, s.puma_pot_v, s.puma_pot_failed, armed, sup);
  // Braked: the power was lost now, or a latched cause's fault-table row brakes the PUMA.
  in.power_lost = watch_arm_power(p, s, a, sup) || sup.puma_braked();
  in.state = sup.state();
  in.pose_valid = control::all_finite(q);
  in.pose_in_range = in.pose_valid && within_rig_limits(q);
  in.arm_power_on = s.arm_power_on;
  in.power_seen_on = p.power_seen_on;
  in.circle = p.circle_mode;
  const PumaMode prev = p.mode;
  p.mode = puma_next_mode(prev, in);

  if (p.mode != PumaMode::kBraked) {
    // The tool's position and the joint range stay watched in every mode but the braked one,
    // whose arm does not move.
    if (in.pose_valid) p.tool_pos_m = p.loop.pose_of(q).p;
    if (!in.pose_in_range) {
      p.limit_faults.inc();
      sup.report(Fault::kPumaLimit);
    }
  }
  const bool entered = p.mode != prev;
  switch (p.mode) {
    case PumaMode::kStart: break;  // never chosen
    case PumaMode::kBraked:
      // After an e-stop the arm stays unpowered on its brakes until the operator's reset:
      // releasing the e-stop must not energise it by itself. The hold restarts from the pose at
      // the reset.
      p.last = cp::PumaLoopOutput{};
      for (auto& t : a.puma_torque_nm) t = 0.0;
      a.arm_power_enable = false;
      return;
    case PumaMode::kUnpowered:
      // Nothing to control: the hold follows the measured pose, so the arm is held where it is
      // the moment its power comes on; no admittance runs meanwhile.
      p.loop.hold_reset();
      p.last = p.loop.hold(q, dt);
      break;
    case PumaMode::kHold:
      // READY / SAFE_STOP / INIT (supervise restores this after SAFE_STOP's safe outputs).
      if (!holds(prev)) p.loop.hold_reset();
      p.last = in.pose_valid ? p.loop.hold(q, dt) : cp::PumaLoopOutput{};
      write_torque(p.last, a);
      if (!in.pose_valid) a.arm_power_enable = false;  // nothing to hold against: brakes
      return;
    case PumaMode::kCircle:
      if (entered) p.circle.start(q);
      run_circle(p, q, dt, sup);
      break;
    case PumaMode::kAdmittance:
      if (entered) p.loop.engage(q, s.ft);  // F/T bias taken at the engage pose
      run_admittance(p, s, q, dt, sup);
      break;
  }
  write_torque(p.last, a);
}

void puma_safe_stop(PumaApp& p, const SensorFrame& s, const Supervisor& sup, ActuatorFrame& a) {
  const cp::Vec6 q = joints(s);
  if (!control::all_finite(q) || p.mode == PumaMode::kBraked || sup.puma_braked()) return;  // safe outputs: zero torque, arm power off (brakes)
  if (!holds(p.mode)) {
    // The fault latched during this period's active step (or before the first): hold now.
    p.loop.hold_reset();
    p.last = p.loop.hold(q, 0.0);
    p.mode = PumaMode::kHold;
  }
  write_torque(p.last, a);
}

}  // namespace exo::app
