#include "firmware/control/puma_kinematics.hpp"
#include "firmware/control/all_finite.hpp"
#include "firmware/control/puma_mat3.hpp"

#include "firmware/core/pair.hpp"
#include "firmware/core/trig.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace exo::control::puma {

namespace {
constexpr double kTwoPi = 2.0 * kPi;

using mat3::mul;
using mat3::mul_t;

// qd z (z the joint axis), as Eigen's scalar * (0, 0, 1) forms it.
[[gnu::always_inline]] inline Vec3 along_z(double qd) { return Vec3(qd * 0.0, qd * 0.0, qd * 1.0); }

double wrap_pi(double a) {
  // Already in (-pi, pi]: fmod would return a itself (it is exact) and no branch below applies.
  if (a > -kPi && a <= kPi) return a;
  a = std::fmod(a, kTwoPi);
  if (a > kPi) a -= kTwoPi;
  if (a <= -kPi) a += kTwoPi;
  return a;
}

// The arm's geometry (see docs/dynamics.md): wrist centre
//   x = c1 r - s1 dd, y = s1 r + c1 dd, z = -(s2 X + c2 Y), r = c2 X - s2 Y,
//   X = a2 + a3 c3 + d4 s3, Y = a3 s3 - d4 c3, dd = d2 + d3.
constexpr double kD2 = 0.2435, kA2 = 0.4318, kD3 = -0.0934, kA3 = -0.0203, kD4 = 0.4331;
constexpr double kDd = kD2 + kD3;

// R01 (as Identity * R1, the product forward_frames forms) of a shoulder angle's cos and sin, then
// R03 of the arm's angles on it: a shoulder's two elbows share its R01. The cosines and sines are
// trig::sin_cos of the angles, which link_transform would take.
Mat3 shoulder_rotation(double cos_q1, double sin_q1) {
  Mat3 Ri;
  Vec3 p;
  link_transform(1, cos_q1, sin_q1, Ri, p);
  return mul(Mat3::Identity(), Ri);
}
Mat3 arm_rotation(const Mat3& R01, double cos_q2, double sin_q2, double cos_q3, double sin_q3) {
  Mat3 R2, R3;
  Vec3 p;
  link_transform(2, cos_q2, sin_q2, R2, p);
  link_transform(3, cos_q3, sin_q3, R3, p);
  return mul(mul(R01, R2), R3);
}

// The six joint transforms of q (link_transform), for the functions that need several things of
// one q.
struct Links {
  Mat3 R[kDof];
  Vec3 P[kDof];
  explicit Links(const Vec6& q) {
    for (int i = 0; i < kDof; ++i) link_transform(i + 1, q[i], R[i], P[i]);
  }
  explicit Links(const JointTrig& t) {  // the same: link_transform's cos and sin are these
    for (int i = 0; i < kDof; ++i) link_transform(i + 1, t.c[i], t.s[i], R[i], P[i]);
  }
};

// Frame i of l on frame i-1 (R, p), into f.R[i] column by column (mat3::mul_into) and f.p[i].
[[gnu::always_inline]] inline void frame_into(const Links& l, const Mat3& R, const Vec3& p, unsigned i, Frames& f) {
  f.p[i] = p + mul(R, l.P[i]);
  for (int j = 0; j < 3; ++j) mat3::mul_into(R, l.R[i].data() + 3 * j, f.R[i].data() + 3 * j);
}

// Into f (a memo's, with no copy), and as a value. Each R0[i] = R0[i-1] R[i] (R0[-1] = Identity)
// is written straight into f.R[i] and read from there by the next: a product into a temporary,
// copied into R and f.R[i] by 16-byte loads across its columns' 16- and 8-byte stores, stalled the
// store forwarding twice a frame. Frame 1 on its own: the identity's products folded, not read
// back from memory.
void frames_of(const Links& l, Frames& f) {
  frame_into(l, Mat3::Identity(), Vec3::Zero(), 0, f);
  for (unsigned i = 1; i < static_cast<unsigned>(kDof); ++i) frame_into(l, f.R[i - 1], f.p[i - 1], i, f);
}
Frames frames_of(const Links& l) {
  Frames f;
  frames_of(l, f);
  return f;
}

Mat6 jacobian_of(const Frames& f) {
  Mat6 J;
  const Vec3 pe = f.p[5];
  for (int i = 0; i < kDof; ++i) {
    const Vec3 z = f.R[static_cast<unsigned>(i)].col(2);
    J.block<3, 1>(0, i) = z.cross(pe - f.p[static_cast<unsigned>(i)]);
    J.block<3, 1>(3, i) = z;
  }
  return J;
}

// R06: frames_of(l).R[5] (the product of l.R in order).
Vec6 jacobian_dot_qd_of(const Links& l, const Mat3& R06, const Vec6& qd) {
  // Craig's outward recursion with qdd = 0 and no gravity gives the tool's classical
  // acceleration in frame 6; rotate it to the base.
  Vec3 w = Vec3::Zero(), wd = Vec3::Zero(), vd = Vec3::Zero();
  for (int i = 0; i < kDof; ++i) {
    const Mat3& R = l.R[i];
    const Vec3& P = l.P[i];
    const Vec3 w_rot = mul_t(R, w);
    const Vec3 vd_new = mul_t(R, Vec3(wd.cross(P) + w.cross(w.cross(P)) + vd));
    wd = mul_t(R, wd) + w_rot.cross(along_z(qd[i]));
    w = w_rot + along_z(qd[i]);
    vd = vd_new;
  }
  Vec6 out;
  out.head<3>() = mul(R06, vd);
  out.tail<3>() = mul(R06, wd);
  return out;
}
}  // namespace

const char* to_string(KinFault f) {
  switch (f) {
    case KinFault::kNone: return "ok";
    case KinFault::kUnreachable: return "unreachable";
    case KinFault::kJointLimit: return "joint limit";
    case KinFault::kSingular: return "near singularity";
    case KinFault::kBadInput: return "bad input";
  }
  return "?";
}

Frames forward_frames(const Vec6& q) { return frames_of(Links(q)); }

Pose forward(const Vec6& q) {
  const Frames f = forward_frames(q);
  return Pose{f.R[5], f.p[5]};
}

void JointMemo::Entry::rekey(const Vec6& x) {
  q = x;
  valid = true;
  have_trig = have_frames = have_mass = have_mass_inverse = have_gravity = have_coriolis = false;
}

namespace {
// value, evaluated by f the first time it is asked for since the key changed.
template <class T, class F>
const T& once(bool& have, T& value, F f) {
  if (!have) {
    value = f();
    have = true;
  }
  return value;
}
}  // namespace

const JointTrig& JointMemo::Entry::trig_now() {
  return once(have_trig, trig, [&] { return joint_trig(q); });
}

const Frames& JointMemo::Entry::frames_now() {
  if (!have_frames) {
    frames_of(Links(trig_now()), frames);  // into the memo (once()'s assignment would copy 576 bytes)
    pose = Pose{frames.R[5], frames.p[5]};
    have_frames = true;
  }
  return frames;
}

const Mat6& JointMemo::Entry::mass_matrix_now() {
  if (!have_mass) {
    abbrev_mass_matrix(trig_now(), mass);  // into the memo (once()'s assignment would copy the 6 x 6)
    have_mass = true;
  }
  return mass;
}

const Mat6& JointMemo::Entry::mass_inverse_now() {
  if (!have_mass_inverse) {
    spd_inverse(mass_matrix_now(), mass_inverse);  // into the memo (an assignment would copy the 6 x 6)
    have_mass_inverse = true;
  }
  return mass_inverse;
}

const Vec6& JointMemo::Entry::gravity_now() {
  return once(have_gravity, gravity, [&] { return abbrev_gravity(trig_now()); });
}

const CoriolisTerms& JointMemo::Entry::coriolis_terms_now() {
  if (!have_coriolis) {
    abbrev_coriolis_terms(trig_now(), coriolis);  // into the memo (once()'s assignment would copy 55 terms)
    have_coriolis = true;
  }
  return coriolis;
}

Mat6 jacobian(const Vec6& q) { return jacobian_of(forward_frames(q)); }
Mat6 jacobian(const Frames& f) { return jacobian_of(f); }

Vec6 jacobian_dot_qd(const Vec6& q, const Vec6& qd) {
  const Links l(q);
  return jacobian_dot_qd_of(l, frames_of(l).R[5], qd);
}

SingularityMargins singularity_margins(const Vec6& q) {
  const Mat6 J = jacobian(q);
  const Eigen::Matrix3d A = J.block<3, 3>(0, 0);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(A);
  return SingularityMargins{svd.singularValues()[2], std::fabs(trig::sin_cos(q[4]).sin)};
}

// Two joints at a time (GCC's vector extension): each lane min <= q <= max, false for a NaN.
bool within_limits(const Vec6& q, const JointLimits& lim) {
  I64x2 in = {-1, -1};
  for (int i = 0; i < kDof; i += 2) {
    const F64x2 v = load_pair(q.data() + i);
    in &= (v >= load_pair(lim.min_rad.data() + i)) & (v <= load_pair(lim.max_rad.data() + i));
  }
  return in[0] != 0 && in[1] != 0;
}

namespace {
// The analytic inverse in its parts: the geometry every branch shares (the wrist centre's reach
// and azimuth, and the elbow's two angles: k depends on r^2 = rho^2 alone, so both shoulders have
// the same q3 and the same trig::sin_cos of it), each shoulder's angle and elevation, each
// (shoulder, elbow) branch's arm and R36, and its up to two wrist flips. inverse_all runs them all
// in order; inverse_nearest only the parts that can hold the nearest solution.
struct IkGeometry {
  bool ok = false, reach = false;  // reach: the elbow can reach the wrist centre
  double rho = 0, azimuth = 0;
  double q3[2] = {}, c3[2] = {}, s3[2] = {};  // elbow e's angle; its cos and sin once asked for
  bool have_trig3[2] = {};
};
// target finite (its callers check it).
IkGeometry ik_geometry(const Pose& target) {
  IkGeometry g;
  const Vec3& p = target.p;
  const double rho2 = p.x() * p.x() + p.y() * p.y() - kDd * kDd;
  if (rho2 < 0.0) return g;
  g.rho = std::sqrt(rho2);
  g.azimuth = trig::atan2(p.y(), p.x());
  g.ok = true;
  const double ra = std::sqrt(kA3 * kA3 + kD4 * kD4), phi = std::atan2(kD4, kA3);
  // r^2 of either shoulder (r = +-rho: the same product).
  const double k = (g.rho * g.rho + p.z() * p.z() - kA2 * kA2 - kA3 * kA3 - kD4 * kD4) / (2.0 * kA2);
  const double ck = k / ra;
  if (ck > 1.0 || ck < -1.0) return g;
  const double acos_ck = std::acos(ck);
  for (int e = 0; e < 2; ++e) g.q3[e] = phi + (e == 0 ? 1.0 : -1.0) * acos_ck;
  g.reach = true;
  return g;
}

struct IkShoulder {
  double r = 0, q1 = 0, elevation = 0, c1 = 0, s1 = 0;  // c1, s1: q1's, with R01
  bool have_elevation = false, have_R01 = false;
  Mat3 R01;
};
IkShoulder ik_shoulder(const IkGeometry& g, int shoulder) {
  IkShoulder sh;
  sh.r = shoulder == 0 ? g.rho : -g.rho;
  sh.q1 = g.azimuth - trig::atan2(kDd, sh.r);
  return sh;
}

// Branch (shoulder sh, elbow e)'s arm angles (c2, s2: q2's cos and sin) and R36 = R03^T R06 =
// [[., ., s5 c4], [s5 c6, -s5 s6, -c5], [., ., s5 s4]], with h = |s5| = hypot(M02, M22).
struct IkArm {
  Vec6 qa;
  Mat3 M;
  double h = 0, c2 = 0, s2 = 0;
};
void set_shoulder_trig(IkShoulder& sh, const trig::SinCos& t1) {
  sh.c1 = t1.cos;
  sh.s1 = t1.sin;
  sh.R01 = shoulder_rotation(t1.cos, t1.sin);
  sh.have_R01 = true;
}
IkArm ik_arm(const Pose& target, IkGeometry& g, IkShoulder& sh, int e) {
  if (!g.have_trig3[e]) {
    trig::SinCos t3;
    if (sh.have_R01) {
      t3 = trig::sin_cos(g.q3[e]);
    } else {  // the branch's first: q1's with q3's in one sin_cos2 (the same bits as sin_cos of each)
      trig::SinCos t1;
      trig::sin_cos2(g.q3[e], sh.q1, t3, t1);
      set_shoulder_trig(sh, t1);
    }
    g.c3[e] = t3.cos;
    g.s3[e] = t3.sin;
    g.have_trig3[e] = true;
  }
  if (!sh.have_elevation) {
    sh.elevation = trig::atan2(-target.p.z(), sh.r);
    sh.have_elevation = true;
  }
  const double c3 = g.c3[e], s3 = g.s3[e];
  const double X = kA2 + kA3 * c3 + kD4 * s3;
  const double Y = kA3 * s3 - kD4 * c3;
  const double q2 = sh.elevation - trig::atan2(Y, X);
  IkArm a;
  a.qa << sh.q1, q2, g.q3[e], 0.0, 0.0, 0.0;
  if (!sh.have_R01) set_shoulder_trig(sh, trig::sin_cos(sh.q1));
  const trig::SinCos t2 = trig::sin_cos(q2);
  a.c2 = t2.cos;
  a.s2 = t2.sin;
  a.M = mul_t(arm_rotation(sh.R01, t2.cos, t2.sin, c3, s3), target.R);
  a.h = trig::hypot(a.M(0, 2), a.M(2, 2));
  return a;
}

// The arm's wrist flip (0: s5 = h, 1: s5 = -h) as a solution in (-pi, pi]; false for flip 1 at
// the wrist singularity (there it is flip 0's).
bool ik_flip(const IkArm& a, int flip, Vec6& qs) {
  const Mat3& M = a.M;
  const double sg = flip == 0 ? 1.0 : -1.0;
  const double s5 = sg * a.h;
  const bool singular = std::fabs(s5) < 1e-9;
  if (singular && flip == 1) return false;
  qs = a.qa;
  qs[4] = trig::atan2(s5, -M(1, 2));
  if (singular) {
    // Wrist singularity: only q4 + q6 is defined; q4 = 0 here, inverse_nearest fixes it.
    // c5 = 1: M00 = cos(q4 + q6), M01 = -sin(q4 + q6); c5 = -1: M00 = -cos(q4 - q6),
    // M01 = -sin(q4 - q6).
    const double c5 = -M(1, 2) > 0 ? 1.0 : -1.0;
    qs[3] = 0.0;
    qs[5] = c5 > 0 ? trig::atan2(-M(0, 1), M(0, 0)) : -trig::atan2(-M(0, 1), -M(0, 0));
  } else {
    qs[3] = trig::atan2(sg * M(2, 2), sg * M(0, 2));
    qs[5] = trig::atan2(-sg * M(1, 1), sg * M(1, 0));
  }
  for (int i = 0; i < kDof; ++i) qs[i] = wrap_pi(qs[i]);
  return true;
}

// cos and sin of the regular flip's angles from the solve (R01's and R03's for q1-q3; q4-q6 from
// R36's entries whose atan2 they are, each pair over its norm): joint_trig of the solution's
// angles (any 2 pi representative) to rounding.
JointTrig ik_flip_trig(const IkShoulder& sh, const IkGeometry& g, int e, const IkArm& a, int flip) {
  const Mat3& M = a.M;
  const double sg = flip == 0 ? 1.0 : -1.0;
  JointTrig t;
  t.c[0] = sh.c1;
  t.s[0] = sh.s1;
  t.c[1] = a.c2;
  t.s[1] = a.s2;
  t.c[2] = g.c3[e];
  t.s[2] = g.s3[e];
  const auto pair = [&t](int j, double y, double x) {
    const double n = std::sqrt(x * x + y * y);
    t.c[j] = x / n;
    t.s[j] = y / n;
  };
  pair(3, sg * M(2, 2), sg * M(0, 2));
  pair(4, sg * a.h, -M(1, 2));
  pair(5, -sg * M(1, 1), sg * M(1, 0));
  return t;
}

// A solution as inverse_nearest weighs it: each angle the 2 pi representative closest to q_ref
// (q4 kept at the wrist singularity); false when outside the limits, else its distance d.
// wrist_moved: q4 and q6 moved at the wrist singularity (their solve's cos and sin are not theirs).
// regular: the solve's q5 = atan2(+-h, x) is surely off the singularity, |sin q5| = h / hypot(h, x)
// >= h / (h + |x|) far above 1e-9 (by more than the rounding of atan2 and sin), so the test of
// |sin q5| < 1e-9 is not evaluated (it would say false).
bool ik_candidate(Vec6 qs, const Vec6& q_ref, const JointLimits& lim, bool regular, Vec6& q_out, double& d,
                  bool& wrist_moved) {
  wrist_moved = false;
  if (!regular) {
    const trig::SinCos t5 = trig::sin_cos(qs[4]);
    if (std::fabs(t5.sin) < 1e-9) {
      wrist_moved = true;
      // Keep the reference q4 and move the remainder of q4 + q6 (or q6 - q4) to q6.
      const double c5 = t5.cos > 0 ? 1.0 : -1.0;
      qs[5] = qs[5] - c5 * q_ref[3];
      qs[3] = q_ref[3];
    }
  }
  for (int i = 0; i < kDof; ++i) {
    const double lo = lim.min_rad[static_cast<unsigned>(i)], hi = lim.max_rad[static_cast<unsigned>(i)];
    double a = q_ref[i] + wrap_pi(qs[i] - q_ref[i]);
    if (a > hi) a -= kTwoPi;
    if (a < lo) a += kTwoPi;
    if (!(a >= lo && a <= hi)) return false;
    qs[i] = a;
  }
  d = (qs - q_ref).cwiseAbs().maxCoeff();
  q_out = qs;
  return true;
}
}  // namespace

IkSolutions inverse_all(const Pose& target) {
  IkSolutions out;
  if (!all_finite(target.p) || !all_finite(target.R)) return out;
  IkGeometry g = ik_geometry(target);
  if (!g.ok || !g.reach) return out;
  int n = 0;
  for (int shoulder = 0; shoulder < 2; ++shoulder) {
    IkShoulder sh = ik_shoulder(g, shoulder);
    for (int elbow = 0; elbow < 2; ++elbow) {
      const IkArm a = ik_arm(target, g, sh, elbow);
      for (int flip = 0; flip < 2; ++flip)
        if (ik_flip(a, flip, out.q[static_cast<unsigned>(n)])) ++n;
    }
  }
  for (int i = 0; i < n; ++i) out.valid[static_cast<unsigned>(i)] = true;
  out.count = n;
  return out;
}

KinFault inverse_nearest(const Pose& target, const Vec6& q_ref, Vec6& q_out, JointTrig& trig_out,
                         const JointLimits& lim) {
  if (!all_finite(q_ref) || !all_finite(target.p) || !all_finite(target.R)) return KinFault::kBadInput;
  IkGeometry g = ik_geometry(target);
  if (!g.ok || !g.reach) return KinFault::kUnreachable;
  // The nearest over inverse_all's solutions in its order (the first of equal distances), with
  // the parts that cannot hold it left out. A branch's q1 and q3 alone put its solutions at least
  // lb = max(|wrap(q1 - q_ref1)|, |wrap(q3 - q_ref3)|) away (a 2 pi shift for the limits only
  // moves further), and a wrist flip's q5 (flip 1's is flip 0's negated, to rounding) at least
  // |wrap(q5 - q_ref5)|: a part whose bound exceeds a distance already found (by far more than
  // rounding) holds no nearest solution. Shoulder 1's q1 for its bound is azimuth - (pi -
  // atan2(dd, rho)) (dd > 0: atan2(dd, -rho) to rounding), its own atan2 taken only when it is
  // solved. The branch of the smallest bound is solved first.
  IkShoulder sh[2];
  bool have_sh[2] = {};
  sh[0] = ik_shoulder(g, 0);
  have_sh[0] = true;
  const double atan2_dd_rho = g.azimuth - sh[0].q1;  // to rounding
  const double q1_bound[2] = {sh[0].q1, g.azimuth - (kPi - atan2_dd_rho)};
  double lb[4] = {};
  int first = 0;
  for (int b = 0; b < 4; ++b) {
    lb[b] = std::max(std::fabs(wrap_pi(wrap_pi(q1_bound[b / 2]) - q_ref[0])),
                     std::fabs(wrap_pi(wrap_pi(g.q3[b % 2]) - q_ref[2])));
    if (lb[b] < lb[first]) first = b;
  }
  double bound = std::numeric_limits<double>::infinity(), best = 0.0;
  int best_order = 0;
  bool found = false, best_trig = false;  // best_trig: best_t is the solve's (else joint_trig)
  Vec6 best_q;
  JointTrig best_t;
  // Solution `order` (2 branch + flip: inverse_all's order) of arm a weighed; singular: flip 0 at
  // the wrist singularity.
  const auto weigh = [&](const Vec6& qs, int order, const IkArm& a, bool singular) {
    Vec6 qc;
    double d = 0.0;
    bool wrist_moved = false;
    const bool regular = a.h > 2e-9 * (a.h + std::fabs(a.M(1, 2)));
    if (!ik_candidate(qs, q_ref, lim, regular, qc, d, wrist_moved)) return;
    bound = std::min(bound, d);
    if (!found || d < best || (d == best && order < best_order)) {
      best = d;
      best_q = qc;
      best_order = order;
      found = true;
      best_trig = !singular && !wrist_moved;
      const int b = order / 2;
      if (best_trig) best_t = ik_flip_trig(sh[b / 2], g, b % 2, a, order % 2);
    }
  };
  const auto solve = [&](int b) {
    const int s = b / 2;
    if (!have_sh[s]) {
      sh[s] = ik_shoulder(g, s);
      have_sh[s] = true;
    }
    const IkArm a = ik_arm(target, g, sh[s], b % 2);
    Vec6 qs;
    if (!ik_flip(a, 0, qs)) return;
    weigh(qs, 2 * b, a, std::fabs(a.h) < 1e-9);
    if (std::fabs(wrap_pi(-qs[4] - q_ref[4])) > bound + 1e-9) return;
    if (ik_flip(a, 1, qs)) weigh(qs, 2 * b + 1, a, false);
  };
  solve(first);
  for (int b = 0; b < 4; ++b)
    if (b != first && !(lb[b] > bound + 1e-9)) solve(b);
  if (!found) return KinFault::kJointLimit;
  q_out = best_q;
  trig_out = best_trig ? best_t : joint_trig(best_q);
  return KinFault::kNone;
}

namespace {
// sigma_min(A) >= kArmSigmaMin_m, by the SVD unless a bound settles it: sigma3 = |det A| /
// (sigma1 sigma2) and sigma1 sigma2 <= (sigma1^2 + sigma2^2) / 2 <= |A|_F^2 / 2, so sigma3 >=
// 2 |det A| / |A|_F^2. Where that bound clears the threshold by far more than any rounding of the
// determinant, the norm or the SVD (1e-6 relative), the SVD's answer is "not below"; elsewhere
// (and for a non-finite A) it is asked.
bool arm_sigma_at_least_min(const Eigen::Matrix3d& A) {
  const double det = A.determinant(), f2 = A.squaredNorm();
  if (f2 > 0.0 && 2.0 * std::fabs(det) >= kArmSigmaMin_m * (1.0 + 1e-6) * f2) return true;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(A);
  return svd.singularValues()[2] >= kArmSigmaMin_m;
}

// Eigen's PartialPivLU of a 3x3 and its solve, step for step (Eigen 3.4's; the same bits on random,
// tied and singular inputs when this was written: the first largest |pivot|, the column divided by
// it unless it is 0, the Schur update; the unit lower then the upper substitution), without its
// permutation matrix and L1 norm, and inlined.
struct Lu3 {
  double m[3][3];
  int t[3];
  void compute(const Eigen::Matrix3d& a) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[i][j] = a(i, j);
    for (int k = 0; k < 2; ++k) {
      int p = k;
      double big = std::fabs(m[k][k]);
      for (int i = k + 1; i < 3; ++i)
        if (std::fabs(m[i][k]) > big) {
          big = std::fabs(m[i][k]);
          p = i;
        }
      t[k] = p;
      if (big != 0.0) {
        if (p != k)
          for (int j = 0; j < 3; ++j) std::swap(m[k][j], m[p][j]);
        for (int i = k + 1; i < 3; ++i) m[i][k] /= m[k][k];
      }
      for (int i = k + 1; i < 3; ++i)
        for (int j = k + 1; j < 3; ++j) m[i][j] -= m[i][k] * m[k][j];
    }
    t[2] = 2;
  }
  Eigen::Vector3d solve(const Eigen::Vector3d& b) const {
    double y[3] = {b[0], b[1], b[2]};
    for (int k = 0; k < 3; ++k) std::swap(y[k], y[t[k]]);
    y[1] -= m[1][0] * y[0];
    y[2] -= m[2][0] * y[0] + m[2][1] * y[1];
    y[2] /= m[2][2];
    y[1] = (y[1] - m[1][2] * y[2]) / m[1][1];
    y[0] = (y[0] - (m[0][1] * y[1] + m[0][2] * y[2])) / m[0][0];
    return Eigen::Vector3d(y[0], y[1], y[2]);
  }
};

// J at one q, factorised once: the arm block's singularity check (arm_sigma_at_least_min) and the
// two LU factors. Block lower triangular (joints 4-6 do not move the wrist centre): solve the arm,
// then the wrist.
struct RateSolver {
  Links links;
  Frames frames;
  Mat6 J;
  Lu3 arm, wrist;
  bool singular = false;
  explicit RateSolver(const Vec6& q) : RateSolver(Links(q)) {}
  explicit RateSolver(const Links& l) : links(l), frames(frames_of(links)), J(jacobian_of(frames)) {
    const Eigen::Matrix3d A = J.block<3, 3>(0, 0);
    // |sin q5|: link 5's R(0, 1) is -sin q5 (link_transform's trig::sin_cos, negated exactly).
    singular = !arm_sigma_at_least_min(A) || !(std::fabs(links.R[4](0, 1)) >= kWristSinMin);
    if (singular) return;
    arm.compute(A);
    wrist.compute(J.block<3, 3>(3, 3));
  }
  KinFault solve(const Vec6& twist, Vec6& out) const {
    const Eigen::Vector3d qa = arm.solve(twist.head<3>());
    const Eigen::Vector3d qw = wrist.solve(twist.tail<3>() - J.block<3, 3>(3, 0) * qa);
    Vec6 r;
    r << qa, qw;
    if (!all_finite(r)) return KinFault::kSingular;
    out = r;
    return KinFault::kNone;
  }
};
}  // namespace

KinFault cartesian_to_joint_velocity(const Vec6& q, const Vec6& twist, Vec6& qd) {
  if (!all_finite(q) || !all_finite(twist)) return KinFault::kBadInput;
  const RateSolver s(q);
  if (s.singular) return KinFault::kSingular;
  return s.solve(twist, qd);
}

KinFault cartesian_to_joint_acceleration(const Vec6& q, const Vec6& qd, const Vec6& accel, Vec6& qdd) {
  if (!all_finite(qd) || !all_finite(accel)) return KinFault::kBadInput;
  return cartesian_to_joint_velocity(q, accel - jacobian_dot_qd(q, qd), qdd);
}

namespace {
// J of q's cos and sin t in closed form (docs/dynamics.md's geometry; the same J as jacobian(q) to
// rounding, the DH twists taken as exact), solved by its block structure. The wrist centre is
// p = Rz(q1) (r, dd, z) with (r, -z) = P2 + P3, P2 = a2 (c2, s2), P3 = Rot(q2 + q3) (a3, -d4): the
// arm is a planar two-link arm turned by q1. In frame 1's axes the arm block is
//   [[-dd, -(P2y + P3y), -P3y], [r, 0, 0], [0, -r, -P3x]]
// (qd1 from the second row, qd2 and qd3 from a 2x2 whose determinant is P2y P3x - P2x P3y). In
// frame 3's axes the joint axes are z1 = (-s23, -c23, 0), z2 = z3 = (0, 0, 1), z4 = (0, -1, 0),
// z5 = (-s4, 0, c4), z6 = (c4 s5, -c5, s4 s5), and the wrist block [z4 z5 z6] (determinant -s5) is
// inverted on sight. Jdot qd (the acceleration at qdd = 0): the planar arm's centripetal terms
// turned by q1 (with its own centripetal and Coriolis terms), and sum_j w_{j-1} x z_j qd_j for the
// angular part.
struct ClosedRates {
  double c1, s1, c23, s23, c4, s4, c5, s5;
  double p2x, p2y, p3x, p3y, r, det2;
  Eigen::Matrix3d arm;  // the arm block in frame 1's axes, for the singularity check

  explicit ClosedRates(const JointTrig& t)
      : c1(t.c[0]), s1(t.s[0]), c23(t.c[1] * t.c[2] - t.s[1] * t.s[2]), s23(t.s[1] * t.c[2] + t.c[1] * t.s[2]),
        c4(t.c[3]), s4(t.s[3]), c5(t.c[4]), s5(t.s[4]) {
    p2x = kA2 * t.c[1];
    p2y = kA2 * t.s[1];
    p3x = c23 * kA3 + s23 * kD4;
    p3y = s23 * kA3 - c23 * kD4;
    r = p2x + p3x;
    det2 = p2y * p3x - p2x * p3y;
    arm << -kDd, -(p2y + p3y), -p3y, r, 0.0, 0.0, 0.0, -r, -p3x;
  }
  // |sin q5| as link 5's transform has it (link_transform's trig::sin_cos).
  bool singular() const { return !arm_sigma_at_least_min(arm) || !(std::fabs(s5) >= kWristSinMin); }

  // J x = [lin; ang] less the known part h (in frame 1's and frame 3's axes) solved for x.
  KinFault solve(const Vec6& in, const Vec3& h1, const Vec3& h3, Vec6& x) const {
    // Linear part in frame 1's axes: Rz(q1)^T v - h1.
    const double u0 = c1 * in[0] + s1 * in[1] - h1[0], u1 = -s1 * in[0] + c1 * in[1] - h1[1], u2 = in[2] - h1[2];
    const double x1 = u1 / r;
    const double b0 = u0 + kDd * x1;
    const double x2 = (p3y * u2 - p3x * b0) / det2;
    const double x3 = (r * b0 - (p2y + p3y) * u2) / det2;
    // Angular part in frame 3's axes: R03^T w = Rz(q23)^T Rx(90) Rz(q1)^T w, less h3 and the arm's
    // joints' z1 x1 + z2 (x2 + x3).
    const double e0 = c1 * in[3] + s1 * in[4], e1 = -s1 * in[3] + c1 * in[4], e2 = in[5];
    const double f0 = e0, f1 = -e2, f2 = e1;
    const double w0 = c23 * f0 + s23 * f1 - h3[0] + s23 * x1;
    const double w1 = -s23 * f0 + c23 * f1 - h3[1] + c23 * x1;
    const double w2 = f2 - h3[2] - (x2 + x3);
    const double x6 = (c4 * w0 + s4 * w2) / s5;
    const double x5 = c4 * w2 - s4 * w0;
    const double x4 = -w1 - c5 * x6;
    Vec6 out;
    out << x1, x2, x3, x4, x5, x6;
    if (!all_finite(out)) return KinFault::kSingular;
    // Into x from the six values themselves (a copy of out would read its scalars just stored back
    // as pairs: store-forwarding stalls).
    x[0] = x1;
    x[1] = x2;
    x[2] = x3;
    x[3] = x4;
    x[4] = x5;
    x[5] = x6;
    return KinFault::kNone;
  }

  // Jdot qd: h1 the wrist centre's (frame 1's axes), h3 the angular (frame 3's axes).
  void jdot_qd(const Vec6& qd, Vec3& h1, Vec3& h3) const {
    const double w23 = qd[1] + qd[2];
    const double r_dot = -p2y * qd[1] - p3y * w23;
    const double r_ddot = -(p2x * qd[1] * qd[1] + p3x * w23 * w23);
    const double z_ddot = p2y * qd[1] * qd[1] + p3y * w23 * w23;
    h1 = Vec3(-r * qd[0] * qd[0] + r_ddot, -kDd * qd[0] * qd[0] + 2.0 * qd[0] * r_dot, z_ddot);
    const Vec3 z1(-s23, -c23, 0.0), z4(0.0, -1.0, 0.0), z5(-s4, 0.0, c4), z6(c4 * s5, -c5, s4 * s5);
    const Vec3 w3 = qd[0] * z1 + Vec3(0.0, 0.0, w23);
    const Vec3 w4 = w3 + qd[3] * z4;
    const Vec3 w5 = w4 + qd[4] * z5;
    // (z1 x z2) = (-c23, s23, 0) for joints 2 and 3.
    h3 = (qd[0] * w23) * Vec3(-c23, s23, 0.0) + qd[3] * w3.cross(z4) + qd[4] * w4.cross(z5) + qd[5] * w5.cross(z6);
  }
};
}  // namespace

KinFault cartesian_to_joint_rates(const Vec6& q, const JointTrig& t, const Vec6& twist, const Vec6& accel, Vec6& qd,
                                  Vec6& qdd) {
  if (!all_finite(q) || !all_finite(twist)) return KinFault::kBadInput;
  const ClosedRates j(t);
  if (j.singular()) return KinFault::kSingular;
  Vec6 v;
  KinFault f = j.solve(twist, Vec3::Zero(), Vec3::Zero(), v);
  if (f != KinFault::kNone) return f;
  if (!all_finite(accel)) return KinFault::kBadInput;
  Vec3 h1, h3;
  j.jdot_qd(v, h1, h3);
  if (!all_finite(h1) || !all_finite(h3)) return KinFault::kBadInput;
  f = j.solve(accel, h1, h3, qdd);  // written only when it succeeds, as qd below
  if (f != KinFault::kNone) return f;
  qd = v;
  return KinFault::kNone;
}

}  // namespace exo::control::puma
