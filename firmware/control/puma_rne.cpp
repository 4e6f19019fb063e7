#include "firmware/control/puma_rne.hpp"

#include <cmath>

#include "firmware/control/all_finite.hpp"
#include "firmware/core/trig.hpp"

namespace exo::control::puma {

// cos and sin of each row's twist and the row's offset, once (link_transform runs a few dozen
// times per tick).
const std::array<DhLink, kDof> kDhLink = [] {
  std::array<DhLink, kDof> t{};
  for (unsigned i = 0; i < kDof; ++i) {
    const double ca = std::cos(kDh[i].alpha_rad), sa = std::sin(kDh[i].alpha_rad);
    t[i] = DhLink{ca, sa, {kDh[i].a_m, -sa * kDh[i].d_m, ca * kDh[i].d_m}};
  }
  return t;
}();

void link_transform(int i, double q, Mat3& R, Vec3& p) {
  const trig::SinCos t = trig::sin_cos(q);
  link_transform(i, t.cos, t.sin, R, p);
}

Vec6 rne(const Vec6& q, const Vec6& qd, const Vec6& qdd, const RneOptions& opt) {
  const Vec3 z(0.0, 0.0, 1.0);
  Mat3 R[kDof];  // R[i]: rotation of frame i+1 in frame i
  Vec3 P[kDof];
  Vec3 w[kDof], wd[kDof], vd[kDof], F[kDof], N[kDof];
  Vec3 w_prev = Vec3::Zero(), wd_prev = Vec3::Zero(), vd_prev = opt.base_accel_mps2;
  const ArmInertials& arm = opt.payload ? kLoadedArm : kBareArm;
  for (int i = 0; i < kDof; ++i) {
    link_transform(i + 1, q[i], R[i], P[i]);
    const Mat3 Rt = R[i].transpose();
    w[i] = Rt * w_prev + qd[i] * z;
    wd[i] = Rt * wd_prev + (Rt * w_prev).cross(qd[i] * z) + qdd[i] * z;
    vd[i] = Rt * (wd_prev.cross(P[i]) + w_prev.cross(w_prev.cross(P[i])) + vd_prev);
    const auto& c = arm.com_m[static_cast<unsigned>(i)];
    const Vec3 pc(c[0], c[1], c[2]);
    const Vec3 vdc = wd[i].cross(pc) + w[i].cross(w[i].cross(pc)) + vd[i];
    const auto& In = arm.inertia_kgm2[static_cast<unsigned>(i)];
    const Vec3 Iw(In[0] * w[i].x(), In[1] * w[i].y(), In[2] * w[i].z());
    const Vec3 Iwd(In[0] * wd[i].x(), In[1] * wd[i].y(), In[2] * wd[i].z());
    F[i] = arm.mass_kg[static_cast<unsigned>(i)] * vdc;
    N[i] = Iwd + w[i].cross(Iw);
    w_prev = w[i];
    wd_prev = wd[i];
    vd_prev = vd[i];
  }
  // Inward: f_7, n_7 is what the robot exerts on the environment.
  Vec3 f = -opt.tool_force_n, n = -opt.tool_moment_nm;
  Vec6 tau;
  for (int i = kDof - 1; i >= 0; --i) {
    const auto& c = arm.com_m[static_cast<unsigned>(i)];
    const Vec3 pc(c[0], c[1], c[2]);
    Vec3 f_out = f, n_out = n, p_next = Vec3::Zero();
    if (i < kDof - 1) {
      f_out = R[i + 1] * f;
      n_out = R[i + 1] * n;
      p_next = P[i + 1];
    }
    const Vec3 fi = f_out + F[i];
    const Vec3 ni = N[i] + n_out + pc.cross(F[i]) + p_next.cross(f_out);
    tau[i] = ni.z();
    if (opt.motor_inertia) tau[i] += reflected_inertia(i) * qdd[i];
    f = fi;
    n = ni;
  }
  return tau;
}

Mat6 mass_matrix(const Vec6& q, bool motor_inertia, bool payload) {
  RneOptions opt;
  opt.base_accel_mps2 = Vec3::Zero();
  opt.motor_inertia = motor_inertia;
  opt.payload = payload;
  Mat6 H;
  for (int j = 0; j < kDof; ++j) H.col(j) = rne(q, Vec6::Zero(), Vec6::Unit(j), opt);
  return H;
}

Vec6 bias(const Vec6& q, const Vec6& qd, const RneOptions& opt) { return rne(q, qd, Vec6::Zero(), opt); }

Vec6 gravity(const Vec6& q, bool payload) {
  RneOptions opt;
  opt.payload = payload;
  return rne(q, Vec6::Zero(), Vec6::Zero(), opt);
}

Vec6 coriolis(const Vec6& q, const Vec6& qd, bool payload) {
  RneOptions opt;
  opt.base_accel_mps2 = Vec3::Zero();
  opt.payload = payload;
  return rne(q, qd, Vec6::Zero(), opt);
}

bool forward_dynamics(const Vec6& q, const Vec6& qd, const Vec6& tau, Vec6& qdd, const RneOptions& opt) {
  const Mat6 H = mass_matrix(q, opt.motor_inertia, opt.payload);
  const Eigen::LLT<Mat6> llt(H);
  if (llt.info() != Eigen::Success) return false;
  const Vec6 x = llt.solve(tau - bias(q, qd, opt));
  if (!all_finite(x)) return false;
  qdd = x;
  return true;
}

Vec6 friction(const Vec6& qd) {
  Vec6 t;
  for (int i = 0; i < kDof; ++i) {
    const double g = kGearRatio[static_cast<unsigned>(i)];
    const double visc = kMotorViscous[static_cast<unsigned>(i)] * g * g * qd[i];
    double coul = 0.0;
    if (qd[i] > 0.0) coul = kMotorCoulombPos[static_cast<unsigned>(i)] * std::fabs(g);
    if (qd[i] < 0.0) coul = kMotorCoulombNeg[static_cast<unsigned>(i)] * std::fabs(g);
    t[i] = visc + coul;
  }
  return t;
}

}  // namespace exo::control::puma
