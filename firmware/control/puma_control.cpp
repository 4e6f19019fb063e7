#include "firmware/control/puma_control.hpp"

#include <cmath>

#include "firmware/control/all_finite.hpp"
#include "firmware/control/puma_abbrev_dynamics.hpp"
#include "firmware/control/puma_kinematics.hpp"
#include "firmware/core/fixed_point.hpp"
#include "firmware/core/pair.hpp"
#include "firmware/core/trig.hpp"

namespace exo::control::puma {

namespace {
void to_array(const Vec6& v, double (&a)[6]) {
  for (int i = 0; i < 6; ++i) a[i] = v[i];
}
}  // namespace

JointTrig joint_trig(const Vec6& q) {
  JointTrig t;
  for (int i = 0; i < 6; i += 2) {  // two joints at a time: each the bits of trig::sin_cos
    trig::SinCos a, b;
    trig::sin_cos2(q[i], q[i + 1], a, b);
    t.s[i] = a.sin;
    t.c[i] = a.cos;
    t.s[i + 1] = b.sin;
    t.c[i + 1] = b.cos;
  }
  return t;
}

Vec6 abbrev_torque(const Vec6& q, const Vec6& qd, const Vec6& qdd) { return abbrev_torque(joint_trig(q), qd, qdd); }
Vec6 abbrev_gravity(const Vec6& q) { return abbrev_gravity(joint_trig(q)); }
Mat6 abbrev_mass_matrix(const Vec6& q) { return abbrev_mass_matrix(joint_trig(q)); }
Vec6 abbrev_coriolis(const Vec6& q, const Vec6& qd) { return abbrev_coriolis(joint_trig(q), qd); }

Vec6 abbrev_torque(const JointTrig& t, const Vec6& qd, const Vec6& qdd) {
  double a[6], b[6], tau[6];
  to_array(qd, a);
  to_array(qdd, b);
  abbrev::torque(t.s, t.c, a, b, tau);
  return Eigen::Map<Vec6>(tau);
}

// abbrev::torque's sum, term for term: rows i and i + 1 as one SSE2 pair (H's column-major pair of
// them, each lane the row's sum in its order), stored as the pair its readers load.
Vec6 abbrev_torque(const Mat6& H, const Vec6& cqd, const Vec6& g, const Vec6& qdd) {
  Eigen::Vector2d d[6];  // qdd[j] in both lanes, once (tau's stores could alias qdd)
#pragma GCC unroll 6
  for (int j = 0; j < 6; ++j) d[j] = Eigen::Vector2d::Constant(qdd[j]);
  Vec6 tau;
#pragma GCC unroll 3
  for (int i = 0; i < 6; i += 2) {
    Eigen::Vector2d acc = cqd.segment<2>(i) + g.segment<2>(i);
#pragma GCC unroll 6
    for (int j = 0; j < 6; ++j) acc = acc + H.block<2, 1>(i, j).cwiseProduct(d[j]);
    Eigen::Map<Eigen::Vector2d>(tau.data() + i) = acc;
  }
  return tau;
}

Vec6 abbrev_gravity(const JointTrig& t) {
  double g[6];
  abbrev::gravity(abbrev::trig_terms(t.s, t.c), g);
  return Eigen::Map<Vec6>(g);
}

void abbrev_mass_matrix(const JointTrig& t, Mat6& m) {
  double H[6][6];
  abbrev::mass_matrix(abbrev::trig_terms(t.s, t.c), H);
  // H row by row is column-major H^T, and H is symmetric (the generated H[j][i] is H[i][j]): one
  // contiguous copy, not an element-by-element transpose.
  m = Eigen::Map<const Mat6>(&H[0][0]);
}

Mat6 abbrev_mass_matrix(const JointTrig& t) {
  Mat6 m;
  abbrev_mass_matrix(t, m);
  return m;
}

Vec6 abbrev_coriolis(const JointTrig& t, const Vec6& qd) {
  double a[6], c[6];
  to_array(qd, a);
  abbrev::coriolis(abbrev::trig_terms(t.s, t.c), a, c);
  return Eigen::Map<Vec6>(c);
}

static_assert(kCoriolisTerms == abbrev::kCoriolisTerms, "puma_control.hpp's count is the generated model's");

void abbrev_coriolis_terms(const JointTrig& t, CoriolisTerms& k) { abbrev::coriolis_terms(abbrev::trig_terms(t.s, t.c), k.k); }

CoriolisTerms abbrev_coriolis_terms(const JointTrig& t) {
  CoriolisTerms k;
  abbrev_coriolis_terms(t, k);
  return k;
}

Vec6 abbrev_coriolis(const CoriolisTerms& k, const Vec6& qd) {
  double a[6], c[6];
  to_array(qd, a);
  abbrev::coriolis_apply(k.k, a, c);
  return Eigen::Map<Vec6>(c);
}

namespace {
// M^-1 of the leading n x n block of m by Cholesky (spd_inverse's loops, n = 6 or 5), into inv's
// leading block; false (inv untouched) when a pivot is not > 0 or not finite. The loops unrolled
// (#pragma GCC unroll: GCC -O2 kept them as loops with their index arithmetic); the sums in the
// same order as written.
template <int n>
bool spd_inverse_block(const Mat6& m, Mat6& inv) {
  double L[n][n], d[n];  // d: 1 / L(j, j); only the lower triangle of L is used
#pragma GCC unroll 6
  for (int j = 0; j < n; ++j) {
    double a = m(j, j);
#pragma GCC unroll 6
    for (int k = 0; k < j; ++k) a -= L[j][k] * L[j][k];
    if (!(a > 0.0) || !std::isfinite(a)) return false;
    L[j][j] = std::sqrt(a);
    d[j] = 1.0 / L[j][j];
#pragma GCC unroll 6
    for (int i = j + 1; i < n; ++i) {
      double b = m(i, j);
#pragma GCC unroll 6
      for (int k = 0; k < j; ++k) b -= L[i][k] * L[j][k];
      L[i][j] = b * d[j];
    }
  }
  // N = L^-1, lower triangular, column by column.
  double N[n][n];
#pragma GCC unroll 6
  for (int j = 0; j < n; ++j) {
    N[j][j] = d[j];
#pragma GCC unroll 6
    for (int i = j + 1; i < n; ++i) {
      double b = 0.0;
#pragma GCC unroll 6
      for (int k = j; k < i; ++k) b += L[i][k] * N[k][j];
      N[i][j] = -b * d[i];
    }
  }
#pragma GCC unroll 6
  for (int j = 0; j < n; ++j)
#pragma GCC unroll 6
    for (int i = j; i < n; ++i) {
      double b = 0.0;
#pragma GCC unroll 6
      for (int k = i; k < n; ++k) b += N[k][i] * N[k][j];
      inv(i, j) = b;
      inv(j, i) = b;
    }
  return true;
}
}  // namespace

// The abbreviated mass matrix couples joint 6 with no other joint (its row and column are zero
// off the diagonal): then M^-1 is the 5 x 5 block's inverse beside 1 / M(5, 5), the numbers the
// 6 x 6 loops give (their terms through row 5 are products with its zeros) but for the signs of
// zero entries.
void spd_inverse(const Mat6& m, Mat6& inv) {
  if (m(5, 0) == 0.0 && m(5, 1) == 0.0 && m(5, 2) == 0.0 && m(5, 3) == 0.0 && m(5, 4) == 0.0) {
    const double a = m(5, 5);
    if (a > 0.0 && std::isfinite(a) && spd_inverse_block<5>(m, inv)) {
      const double d = 1.0 / std::sqrt(a);
      for (int i = 0; i < 5; ++i) inv(i, 5) = inv(5, i) = 0.0;
      inv(5, 5) = 0.0 + d * d;
      return;
    }
    inv = m.inverse();
    return;
  }
  if (!spd_inverse_block<6>(m, inv)) inv = m.inverse();
}

Mat6 spd_inverse(const Mat6& m) {
  Mat6 inv;
  spd_inverse(m, inv);
  return inv;
}

Vec6 abbrev_torque_q16(const Vec6& q, const Vec6& qd, const Vec6& qdd) {
  q16_16 s[6], c[6], a[6], b[6], tau[6];
  for (int i = 0; i < 6; ++i) {
    const q16_16 qi(q[i]);
    s[i] = scalar::sin(qi);
    c[i] = scalar::cos(qi);
    a[i] = q16_16(qd[i]);
    b[i] = q16_16(qdd[i]);
  }
  abbrev::torque(s, c, a, b, tau);
  Vec6 out;
  for (int i = 0; i < 6; ++i) out[i] = tau[i].to_double();
  return out;
}

namespace {
// Per joint: the viscous gain kMotorViscous G G and the Coulomb levels (kMotorCoulombPos or
// -kMotorCoulombNeg) |G|, each the product the formula forms (constant-folded: the same rounding).
struct FrictionGains {
  alignas(16) double viscous[kDof];
  alignas(16) double coulomb_pos[kDof];
  alignas(16) double coulomb_neg[kDof];
};
constexpr FrictionGains kFriction = [] {
  FrictionGains f{};
  for (unsigned u = 0; u < kDof; ++u) {
    const double g = kGearRatio[u], abs_g = g < 0.0 ? -g : g;
    f.viscous[u] = kMotorViscous[u] * g * g;
    f.coulomb_pos[u] = kMotorCoulombPos[u] * abs_g;
    f.coulomb_neg[u] = -kMotorCoulombNeg[u] * abs_g;
  }
  return f;
}();
}  // namespace

// Two joints at a time as one SSE2 pair (GCC's vector extension: each lane the scalar formula's
// operations in its order): the ramp clamp(qd / ramp, -1, 1) as clamp_between takes it (NaN gives
// 1), its sign picking the Coulomb level, viscous qd + Coulomb ramp.
Vec6 friction_feedforward(const Vec6& qd, double ramp_radps) {
  using P = F64x2;
  const P one = {1.0, 1.0}, minus_one = {-1.0, -1.0}, zero = {0.0, 0.0}, ramp = {ramp_radps, ramp_radps};
  const bool smooth = ramp_radps > 0.0;
  Vec6 out;
#pragma GCC unroll 3
  for (int i = 0; i < 6; i += 2) {
    const P v = load_pair(qd.data() + i);
    P r;
    if (smooth) {
      const P x = v / ramp;
      const P y = x <= one ? x : one;  // !(x <= 1) ? 1 : x
      r = minus_one > y ? minus_one : y;
    } else {
      r = v > zero ? one : minus_one;
    }
    const P coul = r >= zero ? load_pair(kFriction.coulomb_pos + i) : load_pair(kFriction.coulomb_neg + i);
    store_pair(out.data() + i, load_pair(kFriction.viscous + i) * v + coul * r);
  }
  return out;
}

CtOutput ComputedTorque::update(const JointRef& ref_in, const Vec6& q, const Vec6& qd, JointMemo& memo) {
  CtOutput out;
  if (!all_finite(q) || !all_finite(qd) || !all_finite(ref_in.q) || !all_finite(ref_in.qd) ||
      !all_finite(ref_in.qdd)) {
    out.overspeed = true;
    overspeeds_.inc();
    return out;
  }
  // Joint velocity limits: the reference never asks for more than the limit (and stops
  // accelerating a clipped joint further); the arm moving well past it is a fault.
  JointRef ref = ref_in;
  for (int i = 0; i < 6; ++i) {
    const double vmax = cfg_.velocity_max_radps[i];
    if (std::fabs(ref.qd[i]) > vmax) {
      ref.qd[i] = std::copysign(vmax, ref.qd[i]);
      if (ref.qdd[i] * ref.qd[i] > 0.0) ref.qdd[i] = 0.0;
      out.velocity_limited = true;
    }
    if (std::fabs(qd[i]) > cfg_.overspeed_factor * vmax) out.overspeed = true;
  }
  const Vec6 e = ref.q - q, ed = ref.qd - qd;
  Vec6 tau;
  switch (cfg_.mode) {
    case CtMode::kComputedTorqueAbbrev:
    case CtMode::kComputedTorqueFull: {
      const Vec6 qdd_cmd = ref.qdd + cfg_.kv_per_s.cwiseProduct(ed) + cfg_.kp_per_s2.cwiseProduct(e);
      if (cfg_.mode == CtMode::kComputedTorqueAbbrev) {
        JointMemo::Terms t = memo.at(q);
        tau = abbrev_torque(t.mass_matrix(), abbrev_coriolis(t.coriolis_terms(), qd), t.gravity(), qdd_cmd);
      } else {
        tau = rne(q, qd, qdd_cmd);
      }
      if (cfg_.friction_compensation) tau += friction_feedforward(ref.qd, cfg_.coulomb_ramp_radps);
      break;
    }
    case CtMode::kJointPd:
      tau = cfg_.pd_kp_nm_per_rad.cwiseProduct(e) + cfg_.pd_kd_nms_per_rad.cwiseProduct(ed);
      break;
    case CtMode::kJointPdGravity:
      tau = cfg_.pd_kp_nm_per_rad.cwiseProduct(e) + cfg_.pd_kd_nms_per_rad.cwiseProduct(ed) + memo.gravity(q);
      break;
  }
  for (int i = 0; i < 6; ++i) {
    const double m = cfg_.torque_max_nm[i];
    if (tau[i] > m || tau[i] < -m) {
      tau[i] = std::copysign(m, tau[i]);
      out.saturated = true;
    }
  }
  out.tau_nm = tau;
  if (out.saturated) saturations_.inc();
  if (out.velocity_limited) velocity_limits_.inc();
  if (out.overspeed) overspeeds_.inc();
  return out;
}

const Vec6& VelocityEstimator::update(const Vec6& q, double dt_s) {
  if (!primed_ || !(dt_s > 0.0) || !all_finite(q)) {
    q_prev_ = all_finite(q) ? q : q_prev_;
    qd_.setZero();
    primed_ = all_finite(q);
    return qd_;
  }
  const Vec6 raw = (q - q_prev_) / dt_s;
  if (dt_s != gain_dt_s_) {  // the PUMA period is nearly always the same: its coefficient kept
    gain_ = 1.0 - std::exp(-2.0 * kPi * fc_hz_ * dt_s);
    gain_dt_s_ = dt_s;
  }
  const double a = gain_;
  qd_ += a * (raw - qd_);
  q_prev_ = q;
  return qd_;
}

}  // namespace exo::control::puma
