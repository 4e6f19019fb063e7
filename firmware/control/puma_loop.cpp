#include "firmware/control/puma_loop.hpp"

#include "firmware/control/all_finite.hpp"

namespace exo::control::puma {

bool PumaLoop::engage(const Vec6& q, const std::array<double, 6>& ft) {
  if (!all_finite(q)) return false;
  const Pose p = memo_.pose(q);
  if (!ft_.capture_bias(ft, p.R)) return false;
  R_hold_ = p.R;
  adm_.engage(p.p);
  adm_.engage_rotation(p.R);
  ref_ = JointRef{q, Vec6::Zero(), Vec6::Zero()};
  vel_.reset();
  engaged_ = true;
  return true;
}

void PumaLoop::control(const Vec6& q, PumaLoopOutput& out) {
  const CtOutput c = ct_.update(ref_, q, vel_.velocity(), memo_);
  out.tau_nm = c.tau_nm;
  out.overspeed = c.overspeed;
  out.saturated = c.saturated;
}

PumaLoopOutput PumaLoop::step(const Vec6& q, const std::array<double, 6>& ft, bool ft_valid, double dt_s) {
  PumaLoopOutput out;
  vel_.update(q, dt_s);
  if (!engaged_) engage(q, ft);
  const Pose& p = memo_.pose(q);  // the memo's: the step's other users of the memo ask for this q
  Wrench w;
  if (!ft_valid || !ft_.hand_wrench_base(ft, p.R, w)) {
    out.ft_fault = true;
    w = Wrench{};
  }
  hand_ = w;
  const CartesianTarget& tgt = adm_.update(w.force_n, p.p, dt_s, w.torque_nm);
  JointRef r;
  const bool rotating = adm_.config().rotation && adm_.config().mode == AdmittanceMode::kAcceleration;
  out.kin = cartesian_to_joint_ref(tgt, rotating ? tgt.R : R_hold_, ref_.q, r, cfg_.limits);
  if (out.kin == KinFault::kNone) {
    ref_ = r;
  } else {
    // Keep the last reachable reference, at rest, and restart the virtual object there.
    ref_.qd.setZero();
    ref_.qdd.setZero();
    const Pose held = forward(ref_.q);
    adm_.engage(held.p);
    adm_.engage_rotation(held.R);
  }
  control(q, out);
  return out;
}

void PumaLoop::reconfigure_admittance(const AdmittanceConfig& cfg) {
  const CartesianTarget was = adm_.target();
  const auto rotating = [this] { return adm_.config().rotation && adm_.config().mode == AdmittanceMode::kAcceleration; };
  const bool was_rotating = rotating();
  adm_.config() = cfg;
  if (!engaged_) return;
  adm_.engage(was.x, was.v);
  // The orientation does not jump: leaving the rotation holds the body's present orientation;
  // starting it starts the body at rest from the held one.
  if (was_rotating && !rotating()) R_hold_ = was.R;
  if (!was_rotating && rotating()) adm_.engage_rotation(R_hold_);
}

PumaLoopOutput PumaLoop::track(const JointRef& ref, const Vec6& q, double dt_s) {
  vel_.update(q, dt_s);
  ref_ = ref;
  PumaLoopOutput out;
  control(q, out);
  return out;
}

PumaLoopOutput PumaLoop::hold(const Vec6& q, double dt_s) {
  if (dt_s > 0.0) vel_.update(q, dt_s);
  if (!hold_armed_ && all_finite(q)) {
    q_hold_ = q;
    hold_armed_ = true;
    engaged_ = false;  // leaving SAFE_STOP re-engages from the pose then
  }
  ref_ = JointRef{q_hold_, Vec6::Zero(), Vec6::Zero()};
  PumaLoopOutput out;
  control(q, out);
  return out;
}

}  // namespace exo::control::puma
