// One PUMA control step as the app runs it every 3 ms: joint velocity estimate, F/T
// conditioning, the admittance mode, Cartesian target to joint reference, computed torque.
// Pure: measured q, the F/T reading and dt in, joint torques and fault flags out.
#pragma once
#include <array>
#include <cstdint>

#include "firmware/control/puma_admittance.hpp"
#include "firmware/control/puma_control.hpp"

namespace exo::control::puma {

struct PumaLoopConfig {
  CtConfig ct{};
  AdmittanceConfig admittance{};
  FtConfig ft{};
  JointLimits limits{};  // the admittance target's joint range (inverse kinematics)
  double velocity_cutoff_hz = 50.0;
};

struct PumaLoopOutput {
  Vec6 tau_nm = Vec6::Zero();
  KinFault kin = KinFault::kNone;  // the admittance target could not be mapped (reference held)
  bool ft_fault = false;           // the F/T reading was refused (force taken as zero)
  bool overspeed = false;
  bool saturated = false;
  bool fault() const { return kin != KinFault::kNone || overspeed; }
};

class PumaLoop {
 public:
  explicit PumaLoop(const PumaLoopConfig& cfg = {}) : cfg_(cfg), ct_(cfg.ct), ft_(cfg.ft), adm_(cfg.admittance),
                                                       vel_(cfg.velocity_cutoff_hz) {}

  // Starts admittance at the current pose: F/T bias captured, orientation held, target = pose.
  bool engage(const Vec6& q, const std::array<double, 6>& ft);
  // Admittance step.
  PumaLoopOutput step(const Vec6& q, const std::array<double, 6>& ft, bool ft_valid, double dt_s);
  // Joint-space tracking of an external reference (trajectory tests, Fig. 2-14).
  PumaLoopOutput track(const JointRef& ref, const Vec6& q, double dt_s);
  // Holds the joint position captured at the first call after hold_reset(): SAFE_STOP.
  // dt_s = 0 reuses the current velocity estimate (a second call in the same period).
  PumaLoopOutput hold(const Vec6& q, double dt_s);
  void hold_reset() { hold_armed_ = false; }
  // A new admittance configuration while engaged: the virtual object restarts from the current
  // target with its velocity (walls measured from there); the F/T bias is kept.
  void reconfigure_admittance(const AdmittanceConfig& cfg);

  void set_limits(const JointLimits& lim) { cfg_.limits = lim; }
  const JointLimits& limits() const { return cfg_.limits; }

  ComputedTorque& controller() { return ct_; }
  Admittance& admittance() { return adm_; }
  const FtConditioner& ft() const { return ft_; }
  const JointRef& reference() const { return ref_; }
  const Wrench& hand_wrench() const { return hand_; }
  const Vec6& velocity() const { return vel_.velocity(); }
  bool engaged() const { return engaged_; }
  // forward(q) and the other terms of q, evaluated once per distinct q for the loop and the app's
  // other users of the measured joints in the same period (JointMemo).
  const Pose& pose_of(const Vec6& q) { return memo_.pose(q); }
  JointMemo& memo() { return memo_; }

 private:
  // The computed torque of ref_ into out (in place: a copy in and out read its flags, just
  // written byte by byte, back as one word: a store-forwarding stall each way).
  void control(const Vec6& q, PumaLoopOutput& out);
  PumaLoopConfig cfg_;
  ComputedTorque ct_;
  FtConditioner ft_;
  Admittance adm_;
  VelocityEstimator vel_;
  JointRef ref_{};
  Mat3 R_hold_ = Mat3::Identity();
  Wrench hand_{};
  Vec6 q_hold_ = Vec6::Zero();
  bool engaged_ = false, hold_armed_ = false;
  JointMemo memo_{};
};

}  // namespace exo::control::puma
