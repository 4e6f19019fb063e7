#include "firmware/app/puma.hpp"

namespace exo::app {

namespace {
namespace cp = control::puma;

cp::Vec6 joints(const SensorFrame& s) { return Eigen::Map<const cp::Vec6>(s.puma_q_rad.data()); }

void write_torque(const cp::PumaLoopOutput& out, ActuatorFrame& a) {
  for (int i = 0; i < 6; ++i) a.puma_torque_nm[static_cast<unsigned>(i)] = out.tau_nm[i];
  a.arm_power_enable = true;
}
}  // namespace

void puma_control(PumaApp& p, const SensorFrame& s, Supervisor& sup, ActuatorFrame& a, std::uint64_t now_ns) {
  const double dt = p.have_last && now_ns > p.last_ns ? static_cast<double>(now_ns - p.last_ns) * 1e-9 : 3e-3;
  p.last_ns = now_ns;
  p.have_last = true;
  const cp::Vec6 q = joints(s);
  if (q.allFinite()) p.tool_pos_m = cp::forward(q).p;
  if (sup.state() != SupervisorState::kActive || !p.was_active) p.axis_origin_m = p.tool_pos_m.z();  // engage pose
  p.axis_m = p.tool_pos_m.z() - p.axis_origin_m;
  if (!q.allFinite() || !cp::within_limits(q)) {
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
  if (p.last.kin != cp::KinFault::kNone) {
    p.kin_faults.inc();
    sup.latch(Fault::kPumaLimit);
  }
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
