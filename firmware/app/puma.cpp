#include "firmware/app/puma.hpp"

#include "boards/isu_haptic/rig.hpp"

namespace exo::app {

namespace {
namespace cp = control::puma;

cp::Vec6 joints(const SensorFrame& s) { return Eigen::Map<const cp::Vec6>(s.puma_q_rad.data()); }

// The rig's limits (boards/isu_haptic/rig.hpp) replace the model's defaults: the board is the
// one place for hardware figures.
void apply_rig_limits(PumaApp& p) {
  cp::CtConfig cfg = p.loop.controller().config();
  cfg.torque_max_nm = Eigen::Map<const cp::Vec6>(rig::kPumaTorqueLimitNm.data());
  cfg.velocity_max_radps = Eigen::Map<const cp::Vec6>(rig::kPumaVelocityLimitRadS.data());
  p.loop.controller() = cp::ComputedTorque(cfg);
  p.configured = true;
}

bool within_rig_limits(const cp::Vec6& q) {
  for (unsigned i = 0; i < 6; ++i) {
    if (!(q[i] >= rig::kPumaJointMinRad[i] && q[i] <= rig::kPumaJointMaxRad[i])) return false;
  }
  return true;
}

void write_torque(const cp::PumaLoopOutput& out, ActuatorFrame& a) {
  for (int i = 0; i < 6; ++i) a.puma_torque_nm[static_cast<unsigned>(i)] = out.tau_nm[i];
  a.arm_power_enable = true;
}
}  // namespace

void puma_control(PumaApp& p, const SensorFrame& s, Supervisor& sup, ActuatorFrame& a, std::uint64_t now_ns) {
  if (!p.configured) apply_rig_limits(p);
  const double dt = p.have_last && now_ns > p.last_ns ? static_cast<double>(now_ns - p.last_ns) * 1e-9 : 3e-3;
  p.last_ns = now_ns;
  p.have_last = true;
  const cp::Vec6 q = joints(s);
  if (q.allFinite()) {
    p.tool_pos_m = cp::forward(q).p;
    if (!p.have_start) {
      p.tool_start_m = p.tool_pos_m;
      p.have_start = true;
    }
  }
  if (!q.allFinite() || !within_rig_limits(q)) {
    p.limit_faults.inc();
    sup.latch(Fault::kPumaLimit);
  }
  if (sup.state() != SupervisorState::kActive || !q.allFinite()) {
    // READY / SAFE_STOP / INIT: hold (supervise restores this after SAFE_STOP's safe outputs).
    if (!p.holding) p.loop.hold_reset();
    p.last = q.allFinite() ? p.loop.hold(q, dt) : cp::PumaLoopOutput{};
    p.holding = true;
    p.was_active = false;
    write_torque(p.last, a);
    if (!q.allFinite()) a.arm_power_enable = false;  // nothing to hold against: brakes
    return;
  }
  if (!p.was_active) p.loop.engage(q, s.ft);  // F/T bias taken at the engage pose
  p.was_active = true;
  p.holding = false;
  p.last = p.loop.step(q, s.ft, s.ft_valid, dt);
  if (p.last.ft_fault) {
    p.ft_faults.inc();
    if (++p.ft_bad_streak >= 3) sup.latch(Fault::kFtSensor);
  } else {
    p.ft_bad_streak = 0;
  }
  // A target the arm cannot take (out of reach, joint limit, near a singularity) is refused:
  // counted, and the loop holds the last reachable reference at rest. Not latched: the arm is
  // under control, only the hand's push is not followed (e.g. at the workspace edge).
  if (p.last.kin != cp::KinFault::kNone) p.kin_faults.inc();
  if (p.last.overspeed) {
    p.overspeed_faults.inc();
    sup.latch(Fault::kPumaLimit);
  }
  if (p.last.saturated) p.saturations.inc();
  write_torque(p.last, a);
}

void puma_safe_stop(PumaApp& p, const SensorFrame& s, ActuatorFrame& a) {
  const cp::Vec6 q = joints(s);
  if (!q.allFinite()) return;  // safe outputs: zero torque, arm power off (brakes)
  if (!p.holding) {
    // The fault latched during this period's active step: switch to the hold now.
    p.loop.hold_reset();
    p.last = p.loop.hold(q, 0.0);
    p.holding = true;
    p.was_active = false;
  }
  write_torque(p.last, a);
}

}  // namespace exo::app
