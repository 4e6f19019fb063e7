// Full recursive Newton-Euler dynamics of the PUMA 560 (Craig's modified DH, Eigen, double): the
// reference model for the sim plant, the tests and the host tools. Fixed-size Eigen only: no heap.
#pragma once
#include <Eigen/Dense>

#include "firmware/control/puma_params.hpp"

namespace exo::control::puma {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

struct RneOptions {
  // Base acceleration (Craig's gravity trick): (0, 0, g) includes gravity, zero removes it.
  Vec3 base_accel_mps2{0.0, 0.0, kGravity_mps2};
  // Adds the reflected rotor inertia Jm G^2 qdd_i to each joint torque.
  bool motor_inertia = true;
  // The exoskeleton on the flange (kExoPayload merged into link 6): the rig's arm. false: the
  // bare arm, comparable with published PUMA 560 models.
  bool payload = true;
  // Wrench the environment (the hand) applies to the tool (frame 6 origin), in frame 6.
  Vec3 tool_force_n = Vec3::Zero();
  Vec3 tool_moment_nm = Vec3::Zero();
};

// Inverse dynamics: tau = H(q) qdd + C(q, qd) qd + G(q) - J^T F_tool.
Vec6 rne(const Vec6& q, const Vec6& qd, const Vec6& qdd, const RneOptions& opt = {});

// H(q): column j is the RNE torque for qdd = e_j with qd = 0 and no gravity.
Mat6 mass_matrix(const Vec6& q, bool motor_inertia = true, bool payload = true);
// C(q, qd) qd + G(q) (- J^T F_tool): the RNE torque with qdd = 0.
Vec6 bias(const Vec6& q, const Vec6& qd, const RneOptions& opt = {});
// G(q) alone.
Vec6 gravity(const Vec6& q, bool payload = true);
// Coriolis/centripetal torque C(q, qd) qd alone.
Vec6 coriolis(const Vec6& q, const Vec6& qd, bool payload = true);

// Forward dynamics: qdd = H^-1 (tau - bias). Returns false (qdd untouched) if H is not
// positive definite (cannot happen with motor inertia; guards a corrupted state).
bool forward_dynamics(const Vec6& q, const Vec6& qd, const Vec6& tau, Vec6& qdd, const RneOptions& opt = {});

// Joint friction reflected to the joint side (viscous + Coulomb), for the sim plant.
Vec6 friction(const Vec6& qd);

// Transform frame i-1 -> i (i = 1..6) for joint angle q (modified DH).
void link_transform(int i, double q, Mat3& R, Vec3& p);
// Row i-1's twist cos alpha, sin alpha and its offset p = (a, -sin alpha d, cos alpha d) (puma_rne.cpp).
struct DhLink {
  double ca, sa;
  double p[3];
};
extern const std::array<DhLink, kDof> kDhLink;
// The same from cos q and sin q. Inline: the kinematics call it six times per frame set.
inline void link_transform(int i, double cos_q, double sin_q, Mat3& R, Vec3& p) {
  const DhLink& l = kDhLink[static_cast<unsigned>(i - 1)];
  R(0, 0) = cos_q;
  R(1, 0) = sin_q * l.ca;
  R(2, 0) = sin_q * l.sa;
  R(0, 1) = -sin_q;
  R(1, 1) = cos_q * l.ca;
  R(2, 1) = cos_q * l.sa;
  R(0, 2) = 0.0;
  R(1, 2) = -l.sa;
  R(2, 2) = l.ca;
  p = Vec3(l.p[0], l.p[1], l.p[2]);
}

}  // namespace exo::control::puma
