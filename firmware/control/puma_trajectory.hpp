// The dissertation's high-speed tracking check (Fig. 2-14) as a reference generator for the app:
// the tool (frame 6 origin) on a circle of radius r in the constant-x plane through the start
// pose's tool position, orientation held, at angular rate w. The rate ramps up linearly over
// ramp_s from rest (phase w t^2 / (2 ramp) until ramp, then w (t - ramp / 2)), so the reference
// starts where the arm is, at rest. Inverse kinematics nearest to the previous reference; a
// fault keeps the previous reference at rest.
#pragma once
#include <cmath>

#include "firmware/control/puma_admittance.hpp"

namespace exo::control::puma {

struct CircleConfig {
  double radius_m = 0.1;
  double rate_radps = 2.0 * kPi;
  double ramp_s = 0.5;
  // kLineSine (the hand impedance test of Fig. 3-6 to 3-9): the tool oscillates along one base
  // axis, x = x0 + radius_m sin(phase) e_axis, with the same ramped phase.
  enum class Shape { kCircle, kLineSine };
  Shape shape = Shape::kCircle;
  int axis = 0;  // 0 x, 1 y, 2 z (base frame)
};

class CircleTrajectory {
 public:
  explicit CircleTrajectory(const CircleConfig& cfg = {}) : cfg_(cfg) {}
  void start(const Vec6& q0) {
    start_ = forward(q0);
    ref_ = JointRef{q0, Vec6::Zero(), Vec6::Zero()};
    t_s_ = 0.0;
  }
  // The Cartesian target at time t since start.
  CartesianTarget target(double t) const {
    const double w = cfg_.rate_radps, r = cfg_.radius_m, T = cfg_.ramp_s;
    double ph = 0.0, phd = w, phdd = 0.0;
    if (t < 0.0) {
      phd = 0.0;
    } else if (T > 0.0 && t < T) {
      ph = 0.5 * w * t * t / T;
      phd = w * t / T;
      phdd = w / T;
    } else {
      ph = w * (t - 0.5 * T);
    }
    const double c = std::cos(ph), s = std::sin(ph);
    CartesianTarget tgt;
    if (cfg_.shape == CircleConfig::Shape::kLineSine) {
      Vec3 e = Vec3::Zero();
      e(cfg_.axis < 0 || cfg_.axis > 2 ? 0 : cfg_.axis) = 1.0;
      tgt.x = start_.p + e * (r * s);
      tgt.v = e * (r * c * phd);
      tgt.a = e * (-r * s * phd * phd + r * c * phdd);
      return tgt;
    }
    tgt.x = start_.p + Vec3(0.0, r * c - r, r * s);
    tgt.v = Vec3(0.0, -r * s, r * c) * phd;
    tgt.a = Vec3(0.0, -r * c, -r * s) * (phd * phd) + Vec3(0.0, -r * s, r * c) * phdd;
    return tgt;
  }
  // Advances by dt and returns the joint reference there.
  KinFault advance(double dt_s, const JointLimits& lim, JointRef& out) {
    t_s_ += dt_s;
    JointRef r;
    const KinFault f = cartesian_to_joint_ref(target(t_s_), start_.R, ref_.q, r, lim);
    if (f == KinFault::kNone) {
      ref_ = r;
    } else {
      ref_.qd.setZero();
      ref_.qdd.setZero();
    }
    out = ref_;
    return f;
  }
  double time_s() const { return t_s_; }
  const CircleConfig& config() const { return cfg_; }

 private:
  CircleConfig cfg_;
  Pose start_{};
  JointRef ref_{};
  double t_s_ = 0.0;
};

}  // namespace exo::control::puma
