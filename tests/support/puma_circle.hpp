// The dissertation's high-speed check (Fig. 2-14) as a joint reference: the tool on a 0.1 m
// radius circle in the constant-x plane through the working pose's tool, 2 pi rad/s, the tool
// orientation held. Shared by the PUMA accuracy and closed-loop tests.
#pragma once
#include <cmath>

#include "firmware/control/puma_admittance.hpp"

namespace exo::test {

// A working pose away from the singularities, wrist bent so the held orientation is regular.
inline control::puma::Vec6 puma_home() {
  return (control::puma::Vec6() << 0.0, -0.35, 0.5, 0.0, 0.75, 0.0).finished();
}

// The reference at time t, by inverse kinematics nearest to q_prev. ok = false on a fault.
inline control::puma::JointRef puma_circle_ref(double t, const control::puma::Vec6& q_prev, bool* ok = nullptr) {
  namespace puma = control::puma;
  const puma::Pose centre = puma::forward(puma_home());
  const double w = 2.0 * puma::kPi, r = 0.1;
  puma::CartesianTarget tgt;
  tgt.x = centre.p + puma::Vec3(0.0, r * std::cos(w * t) - r, r * std::sin(w * t));
  tgt.v = puma::Vec3(0.0, -r * w * std::sin(w * t), r * w * std::cos(w * t));
  tgt.a = puma::Vec3(0.0, -r * w * w * std::cos(w * t), -r * w * w * std::sin(w * t));
  puma::JointRef ref;
  const bool good = puma::cartesian_to_joint_ref(tgt, centre.R, q_prev, ref) == puma::KinFault::kNone;
  if (ok) *ok = good;
  return ref;
}

}  // namespace exo::test
