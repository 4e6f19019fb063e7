// PUMA kinematics: the Jacobian against finite differences of forward kinematics, Jdot qd
// against a finite difference of J qd, and the inverse kinematics round trip on 10,000 random
// reachable poses.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <cstring>
#include <random>
#include <vector>

#include "firmware/control/puma_kinematics.hpp"

namespace puma = exo::control::puma;
using puma::Mat3;
using puma::Mat6;
using puma::Vec3;
using puma::Vec6;

namespace {

// inverse_nearest's solution (its cos and sin, for the rate solver, left out here).
puma::KinFault nearest(const puma::Pose& target, const Vec6& q_ref, Vec6& q_out, const puma::JointLimits& lim = {}) {
  puma::JointTrig t;
  return puma::inverse_nearest(target, q_ref, q_out, t, lim);
}

// worst = max(worst, |got - want| / |want|).
void keep_worst(double& worst, const Vec6& got, const Vec6& want) {
  worst = std::max(worst, (got - want).norm() / want.norm());
}

Vec6 random_q(std::mt19937& rng) {
  Vec6 q;
  for (int i = 0; i < 6; ++i) {
    std::uniform_real_distribution<double> u(puma::kJointMin_rad[static_cast<unsigned>(i)],
                                             puma::kJointMax_rad[static_cast<unsigned>(i)]);
    q[i] = u(rng);
  }
  return q;
}

// Rotation error angle between two rotation matrices.
double rot_err(const Mat3& a, const Mat3& b) {
  const double c = std::clamp(((a.transpose() * b).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

Vec3 rot_vec(const Mat3& R) {  // small-angle log map
  return 0.5 * Vec3(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
}

}  // namespace

TEST(PumaKinematics, ZeroPoseMatchesTheDhTable) {
  // q = 0: wrist centre at x = a2 + a3 = 0.4115, y = d2 + d3 = 0.1501, z = d4 = 0.4331
  // (link 3 points up from the elbow).
  const puma::Pose p = puma::forward(Vec6::Zero());
  EXPECT_NEAR(p.p.x(), 0.4318 - 0.0203, 1e-12);
  EXPECT_NEAR(p.p.y(), 0.2435 - 0.0934, 1e-12);
  EXPECT_NEAR(p.p.z(), 0.4331, 1e-12);
}

TEST(PumaKinematics, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  for (int n = 0; n < 50; ++n) {
    const Vec6 q = random_q(rng);
    const Mat6 J = puma::jacobian(q);
    const puma::Pose p0 = puma::forward(q);
    for (int j = 0; j < 6; ++j) {
      const double h = 1e-6;
      Vec6 qp = q;
      qp[j] += h;
      const puma::Pose p1 = puma::forward(qp);
      const Vec3 v = (p1.p - p0.p) / h;
      const Vec3 w = rot_vec(p1.R * p0.R.transpose()) / h;
      EXPECT_LT((v - J.block<3, 1>(0, j)).norm(), 1e-5);
      EXPECT_LT((w - J.block<3, 1>(3, j)).norm(), 1e-5);
    }
  }
}

TEST(PumaKinematics, JdotQdMatchesFiniteDifference) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 50; ++n) {
    const Vec6 q = random_q(rng);
    Vec6 qd;
    for (int i = 0; i < 6; ++i) qd[i] = 2.0 * u(rng);
    const double h = 1e-6;
    const Vec6 fd = (puma::jacobian(q + h * qd) * qd - puma::jacobian(q - h * qd) * qd) / (2 * h);
    EXPECT_LT((fd - puma::jacobian_dot_qd(q, qd)).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(PumaKinematics, InverseRoundTripOn10000RandomReachablePoses) {
  std::mt19937 rng(9);
  int tested = 0, worst_sols = 8, nearest_checked = 0;
  double worst_p = 0.0, worst_r = 0.0, worst_q = 0.0;
  while (tested < 10000) {
    const Vec6 q = random_q(rng);
    const puma::Pose target = puma::forward(q);
    // Every returned solution reaches the pose.
    const puma::IkSolutions all = puma::inverse_all(target);
    ASSERT_GE(all.count, 1);
    worst_sols = std::min(worst_sols, all.count);
    for (int s = 0; s < all.count; ++s) {
      const puma::Pose got = puma::forward(all.q[static_cast<unsigned>(s)]);
      worst_p = std::max(worst_p, (got.p - target.p).norm());
      worst_r = std::max(worst_r, rot_err(got.R, target.R));
    }
    // Pick-nearest from a nearby reference gives the generating configuration back wherever the
    // mappings operate (outside the singularity margins, where the solutions are well apart).
    const puma::SingularityMargins m = puma::singularity_margins(q);
    if (m.arm_sigma_min_m > puma::kArmSigmaMin_m && m.wrist_sin > puma::kWristSinMin) {
      ++nearest_checked;
      Vec6 ref = q;
      ref[0] += 0.01;
      ref[3] -= 0.01;
      Vec6 back;
      ASSERT_EQ(nearest(target, ref, back), puma::KinFault::kNone);
      worst_q = std::max(worst_q, (back - q).cwiseAbs().maxCoeff());
    }
    ++tested;
  }
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_r, 1e-6);
  EXPECT_LT(worst_q, 1e-6);
  EXPECT_GE(worst_sols, 4);
  EXPECT_GT(nearest_checked, 8000);
}

// inverse_nearest solves only the branches that can hold the nearest solution: it returns what
// the whole search over inverse_all returns, bit for bit (the nearest in the max-norm over each
// angle's 2 pi representatives within the limits, the first of equal distances), for references
// near the target's configuration, far from it (any branch), near the wrist singularity and
// with limits that exclude branches.
TEST(PumaKinematics, NearestEqualsTheSearchOverAllSolutions) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double two_pi = 2.0 * 3.14159265358979323846;
  auto exhaustive = [&](const puma::Pose& target, const Vec6& q_ref, Vec6& out, const puma::JointLimits& lim) {
    if (!q_ref.allFinite() || !target.p.allFinite() || !target.R.allFinite()) return puma::KinFault::kBadInput;
    const puma::IkSolutions all = puma::inverse_all(target);
    if (all.count == 0) return puma::KinFault::kUnreachable;
    bool found = false;
    double best = 0.0;
    for (int s = 0; s < all.count; ++s) {
      Vec6 qs = all.q[static_cast<unsigned>(s)];
      if (std::fabs(std::sin(qs[4])) < 1e-9) {
        qs[5] = qs[5] - (std::cos(qs[4]) > 0 ? 1.0 : -1.0) * q_ref[3];
        qs[3] = q_ref[3];
      }
      bool ok = true;
      for (int i = 0; i < 6 && ok; ++i) {
        const double lo = lim.min_rad[static_cast<unsigned>(i)], hi = lim.max_rad[static_cast<unsigned>(i)];
        double w = std::fmod(qs[i] - q_ref[i], two_pi);
        if (w > 3.14159265358979323846) w -= two_pi;
        if (w <= -3.14159265358979323846) w += two_pi;
        double a = q_ref[i] + w;
        if (a > hi) a -= two_pi;
        if (a < lo) a += two_pi;
        ok = a >= lo && a <= hi;
        qs[i] = a;
      }
      if (!ok) continue;
      const double d = (qs - q_ref).cwiseAbs().maxCoeff();
      if (!found || d < best) {
        best = d;
        out = qs;
        found = true;
      }
    }
    return found ? puma::KinFault::kNone : puma::KinFault::kJointLimit;
  };
  puma::JointLimits narrow;  // the shoulder's and the elbow's ranges halved: some branches out
  for (unsigned i = 0; i < 3; ++i) {
    narrow.min_rad[i] *= 0.5;
    narrow.max_rad[i] *= 0.5;
  }
  int agree = 0, faults = 0;
  for (int n = 0; n < 20000; ++n) {
    Vec6 q = random_q(rng);
    if (n % 5 == 0) q[4] = 1e-10 * u(rng);  // at the wrist singularity
    const puma::Pose target = puma::forward(q);
    Vec6 ref = q;
    const double spread = n % 4 == 0 ? 3.0 : (n % 4 == 1 ? 0.5 : 0.01);
    for (int i = 0; i < 6; ++i) ref[i] += spread * u(rng);
    const puma::JointLimits& lim = n % 3 == 0 ? narrow : puma::JointLimits{};
    Vec6 a = Vec6::Constant(7.0), b = Vec6::Constant(7.0);
    const puma::KinFault fa = nearest(target, ref, a, lim), fb = exhaustive(target, ref, b, lim);
    ASSERT_EQ(fa, fb) << n;
    if (fa != puma::KinFault::kNone) {
      ++faults;
      continue;
    }
    ASSERT_EQ(std::memcmp(a.data(), b.data(), sizeof(double) * 6), 0) << n << ": " << a.transpose() << " / " << b.transpose();
    ++agree;
  }
  EXPECT_GT(agree, 12000);  // 14471 of 20000 (seed 11)
  EXPECT_GT(faults, 1000);  // joint limits: the narrow ranges
}

// inverse_nearest's cos and sin of its solution (the solve's: q1-q3's std::cos and std::sin, q4-q6
// from R03^T R06 over their norms) for the rate solver: each within rounding of std::cos and
// std::sin of the returned angle. That angle is the solve's
// rounded up to four times (the wrap, the difference from q_ref, the sum, a 2 pi shift), each half
// an ulp of a number under 8 (4.4e-16): 1.8e-15, and the trig's own rounding, a few 1e-16: under
// 2.2e-15 (measured 1.48e-15, seed 5). The rates from them agree with the LU maps of the angle
// to 1e-12 relative away from the singularities (arm sigma_min over 0.1 m, |sin q5| over 0.3;
// measured 1.44e-14).
TEST(PumaKinematics, NearestsTrigIsItsSolutionsToRounding) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0, worst_rate = 0.0;
  int checked = 0, rates = 0;
  for (int n = 0; n < 20000; ++n) {
    Vec6 q = random_q(rng);
    if (n % 7 == 0) q[4] = 1e-10 * u(rng);  // at the wrist singularity: joint_trig's
    const puma::Pose target = puma::forward(q);
    Vec6 ref = q;
    const double spread = n % 3 == 0 ? 3.0 : (n % 3 == 1 ? 0.3 : 0.01);
    for (int i = 0; i < 6; ++i) ref[i] += spread * u(rng);
    Vec6 b = Vec6::Constant(7.0);
    puma::JointTrig t{};
    if (puma::inverse_nearest(target, ref, b, t, {}) != puma::KinFault::kNone) continue;
    for (int i = 0; i < 6; ++i) {
      worst = std::max(worst, std::fabs(t.c[i] - std::cos(b[i])));
      worst = std::max(worst, std::fabs(t.s[i] - std::sin(b[i])));
    }
    ++checked;
    Vec6 twist, acc;
    for (int i = 0; i < 6; ++i) {
      twist[i] = u(rng);
      acc[i] = u(rng);
    }
    Vec6 qd0, qdd0, qd1, qdd1;
    puma::KinFault r0 = puma::cartesian_to_joint_velocity(b, twist, qd0);
    if (r0 == puma::KinFault::kNone) r0 = puma::cartesian_to_joint_acceleration(b, qd0, acc, qdd0);
    const puma::KinFault r1 = puma::cartesian_to_joint_rates(b, t, twist, acc, qd1, qdd1);
    if (r0 != puma::KinFault::kNone || r1 != puma::KinFault::kNone) continue;
    if (puma::singularity_margins(b).arm_sigma_min_m < 0.1 || puma::singularity_margins(b).wrist_sin < 0.3) continue;
    keep_worst(worst_rate, qd1, qd0);
    keep_worst(worst_rate, qdd1, qdd0);
    ++rates;
  }
  EXPECT_LT(worst, 2.2e-15);
  EXPECT_LT(worst_rate, 1e-12);
  EXPECT_GT(checked, 15000);
  EXPECT_GT(rates, 3000);
  std::printf("nearest's trig: %d solutions, largest |t - std::cos/sin| %.3g; rates %d, largest relative %.3g\n", checked,
              worst, rates, worst_rate);
}

TEST(PumaKinematics, WristSingularityKeepsQ4AndReachesThePose) {
  Vec6 q;
  q << 0.3, -0.6, 0.9, 0.7, 0.0, -0.4;
  const puma::Pose target = puma::forward(q);
  Vec6 ref = q;
  ref[3] = 0.2;
  Vec6 back;
  ASSERT_EQ(nearest(target, ref, back), puma::KinFault::kNone);
  EXPECT_NEAR(back[3], 0.2, 1e-12);
  const puma::Pose got = puma::forward(back);
  EXPECT_LT((got.p - target.p).norm(), 1e-9);
  EXPECT_LT(rot_err(got.R, target.R), 1e-6);
}

TEST(PumaKinematics, UnreachableAndBadInputAreFaultsNotNaN) {
  puma::Pose far;
  far.p = Vec3(2.0, 0.0, 0.0);
  Vec6 out = Vec6::Constant(7.0);
  EXPECT_EQ(nearest(far, Vec6::Zero(), out), puma::KinFault::kUnreachable);
  puma::Pose inner;  // inside the shoulder offset cylinder (x^2 + y^2 < dd^2)
  inner.p = Vec3(0.05, 0.0, 0.3);
  EXPECT_EQ(nearest(inner, Vec6::Zero(), out), puma::KinFault::kUnreachable);
  puma::Pose nan;
  nan.p = Vec3(std::nan(""), 0.0, 0.0);
  EXPECT_EQ(nearest(nan, Vec6::Zero(), out), puma::KinFault::kBadInput);
  EXPECT_EQ(out, Vec6::Constant(7.0));
}

TEST(PumaKinematics, VelocityAndAccelerationMapsInvertTheJacobian) {
  Vec6 q;
  q << 0.2, -0.5, 0.8, 0.3, 0.9, -0.2;
  Vec6 qd;
  qd << 0.3, -0.2, 0.5, 1.0, -0.7, 0.4;
  const Vec6 twist = puma::jacobian(q) * qd;
  Vec6 back;
  ASSERT_EQ(puma::cartesian_to_joint_velocity(q, twist, back), puma::KinFault::kNone);
  EXPECT_LT((back - qd).cwiseAbs().maxCoeff(), 1e-10);
  Vec6 qdd;
  qdd << 1.0, -2.0, 0.5, 3.0, 1.5, -1.0;
  const Vec6 acc = puma::jacobian(q) * qdd + puma::jacobian_dot_qd(q, qd);
  ASSERT_EQ(puma::cartesian_to_joint_acceleration(q, qd, acc, back), puma::KinFault::kNone);
  EXPECT_LT((back - qdd).cwiseAbs().maxCoeff(), 1e-9);
}

// cartesian_to_joint_rates (J in closed form from q's cos and sin, solved by its blocks) against the
// frames' Jacobian (jacobian, jacobian_dot_qd) it stands for and the LU solves of the maps above:
// J qd gives the twist back and J qdd + Jdot qd the acceleration, and both agree with the maps, to
// 1e-12 relative away from the singularities (arm sigma_min over 0.1 m, |sin q5| over 0.3); the
// same singular verdict as the maps at every pose (the DH twists' cos(pi/2) = 6e-17 aside, the two
// J are one matrix).
TEST(PumaKinematics, ClosedFormRatesInvertTheFramesJacobian) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst_back = 0.0, worst_maps = 0.0;
  int checked = 0, singular = 0;
  for (int n = 0; n < 20000; ++n) {
    Vec6 q = random_q(rng);
    if (n % 10 == 0) q[4] = 0.06 * u(rng);                              // near the wrist's singularity
    if (n % 10 == 1) q[2] = std::atan2(0.4331, -0.0203) + 0.05 * u(rng);  // near the elbow's
    Vec6 twist, acc;
    for (int i = 0; i < 6; ++i) {
      twist[i] = u(rng);
      acc[i] = u(rng);
    }
    Vec6 qd = Vec6::Constant(7.0), qdd = Vec6::Constant(7.0), qd_map, qdd_map;
    const puma::KinFault f = puma::cartesian_to_joint_rates(q, puma::joint_trig(q), twist, acc, qd, qdd);
    const puma::KinFault f_map = puma::cartesian_to_joint_velocity(q, twist, qd_map);
    ASSERT_EQ(f, f_map) << n << ": " << q.transpose();
    if (f != puma::KinFault::kNone) {
      ++singular;
      EXPECT_EQ(qd, Vec6::Constant(7.0));
      EXPECT_EQ(qdd, Vec6::Constant(7.0));
      continue;
    }
    ASSERT_EQ(puma::cartesian_to_joint_acceleration(q, qd_map, acc, qdd_map), puma::KinFault::kNone);
    const puma::SingularityMargins m = puma::singularity_margins(q);
    if (m.arm_sigma_min_m < 0.1 || m.wrist_sin < 0.3) continue;
    const Mat6 J = puma::jacobian(q);
    keep_worst(worst_back, J * qd, twist);
    keep_worst(worst_back, J * qdd + puma::jacobian_dot_qd(q, qd), acc);
    keep_worst(worst_maps, qd, qd_map);
    keep_worst(worst_maps, qdd, qdd_map);
    ++checked;
  }
  EXPECT_LT(worst_back, 1e-12);
  EXPECT_LT(worst_maps, 1e-12);
  EXPECT_GT(checked, 5000);
  EXPECT_GT(singular, 500);
  std::printf("closed-form rates: %d poses, largest relative |J x - b| %.3g, against the LU maps %.3g; %d singular\n",
              checked, worst_back, worst_maps, singular);
}

TEST(PumaKinematics, NearSingularityIsAFaultNotNaN) {
  Vec6 q;
  q << 0.2, -0.5, 0.8, 0.3, 0.01, -0.2;  // wrist nearly straight
  Vec6 out = Vec6::Constant(5.0);
  EXPECT_EQ(puma::cartesian_to_joint_velocity(q, Vec6::Ones(), out), puma::KinFault::kSingular);
  q[4] = 0.9;
  // Elbow stretched: q3 where a3 c3 + d4 s3 = ... maximal reach (q3 = atan2(d4, a3)).
  q[2] = std::atan2(0.4331, -0.0203);
  EXPECT_EQ(puma::cartesian_to_joint_velocity(q, Vec6::Ones(), out), puma::KinFault::kSingular);
  EXPECT_EQ(out, Vec6::Constant(5.0));
  const puma::SingularityMargins m = puma::singularity_margins(q);
  EXPECT_LT(m.arm_sigma_min_m, puma::kArmSigmaMin_m);
}

// The rate maps settle the arm block's singularity check by a determinant bound where it clears
// the threshold (sigma3 >= 2 |det A| / |A|_F^2) and by the SVD elsewhere: the verdict equals the
// SVD's (singularity_margins) on every pose, swept through the elbow's and the shoulder's
// singularities (the wrist kept away from its own), including the poses right at the threshold.
TEST(PumaKinematics, ArmSingularityVerdictEqualsTheSvds) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const double q3_stretched = std::atan2(0.4331, -0.0203);
  int singular = 0, regular = 0;
  for (int n = 0; n < 4000; ++n) {
    Vec6 q;
    q << u(rng), u(rng), u(rng), u(rng), 0.9, u(rng);
    if (n % 2 == 0) q[2] = q3_stretched + 0.05 * u(rng) / 3.0;  // within 0.05 rad of the elbow's
    Vec6 out;
    const bool by_svd = puma::singularity_margins(q).arm_sigma_min_m >= puma::kArmSigmaMin_m;
    const bool by_map = puma::cartesian_to_joint_velocity(q, Vec6::Ones(), out) != puma::KinFault::kSingular;
    EXPECT_EQ(by_map, by_svd) << q.transpose();
    (by_svd ? regular : singular) += 1;
  }
  EXPECT_GT(singular, 100);
  EXPECT_GT(regular, 100);
}

// within_limits (two joints at a time) is each joint's min <= q <= max: the bounds themselves are
// inside, the next double beyond either bound outside, a NaN or an infinite joint outside, on
// every joint in turn.
TEST(PumaKinematics, WithinLimitsIsEachJointInItsRange) {
  const puma::JointLimits lim{};
  Vec6 mid;
  for (unsigned i = 0; i < 6; ++i) mid[i] = 0.5 * (lim.min_rad[i] + lim.max_rad[i]);
  EXPECT_TRUE(puma::within_limits(mid, lim));
  const double inf = std::numeric_limits<double>::infinity();
  for (unsigned i = 0; i < 6; ++i) {
    const auto with = [&](double x) {
      Vec6 q = mid;
      q[i] = x;
      return puma::within_limits(q, lim);
    };
    EXPECT_TRUE(with(lim.min_rad[i])) << i;
    EXPECT_TRUE(with(lim.max_rad[i])) << i;
    EXPECT_FALSE(with(std::nextafter(lim.min_rad[i], -inf))) << i;
    EXPECT_FALSE(with(std::nextafter(lim.max_rad[i], inf))) << i;
    EXPECT_FALSE(with(std::nan(""))) << i;
    EXPECT_FALSE(with(inf)) << i;
    EXPECT_FALSE(with(-inf)) << i;
  }
}

// JointMemo (the PUMA period's shared terms of the measured q) gives, for every q and in any order
// of asking (by q, through q's Terms keyed once, or the q before beside it), what the functions it
// stands for give, bit for bit: a new q after a repeated one, a return to an earlier q (its two
// entries must not keep older terms), -0.0 after 0.0 (the key is q's bits: sin(-0.0) is -0.0) and
// a NaN joint.
TEST(PumaKinematics, JointMemoGivesItsFunctionsValuesForEveryQ) {
  const auto same = [](const auto& a, const auto& b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  std::mt19937 rng(3);
  std::vector<Vec6> qs;
  for (int n = 0; n < 200; ++n) {
    const Vec6 q = random_q(rng);
    qs.insert(qs.end(), {q, q});  // a new q, then the same again
    if (n > 0) {
      const Vec6 earlier = qs[qs.size() - 3 - n % 2];  // back to an earlier one
      qs.push_back(earlier);
    }
  }
  Vec6 z = Vec6::Zero();
  qs.push_back(z);
  z[2] = -0.0;
  qs.push_back(z);
  z[4] = std::nan("");
  qs.insert(qs.end(), {z, z});
  puma::JointMemo memo;
  for (std::size_t k = 0; k < qs.size(); ++k) {
    const Vec6& q = qs[k];
    const puma::JointTrig t = puma::joint_trig(q);
    const puma::Frames f = puma::forward_frames(q);
    const puma::Pose p = puma::forward(q);
    const Mat6 m = puma::abbrev_mass_matrix(q);
    const Vec6 g = puma::abbrev_gravity(q);
    const puma::CoriolisTerms cor = puma::abbrev_coriolis_terms(t);
    switch (k % 4) {  // the accessors in different orders (each fills what the others reuse)
      case 0:
        EXPECT_TRUE(same(memo.trig(q), t)) << k;
        EXPECT_TRUE(same(memo.frames(q), f)) << k;
        EXPECT_TRUE(same(memo.pose(q), p)) << k;
        EXPECT_TRUE(same(memo.mass_matrix(q), m)) << k;
        EXPECT_TRUE(same(memo.gravity(q), g)) << k;
        EXPECT_TRUE(same(memo.coriolis_terms(q).k, cor.k)) << k;
        break;
      case 1:
        EXPECT_TRUE(same(memo.gravity(q), g)) << k;
        EXPECT_TRUE(same(memo.pose(q), p)) << k;
        EXPECT_TRUE(same(memo.mass_matrix(q), m)) << k;
        EXPECT_TRUE(same(memo.trig(q), t)) << k;
        break;
      case 2:
        EXPECT_TRUE(same(memo.coriolis_terms(q).k, cor.k)) << k;
        EXPECT_TRUE(same(memo.mass_matrix(q), m)) << k;
        EXPECT_TRUE(same(memo.frames(q), f)) << k;
        break;
      default: {  // q's terms keyed once (JointMemo::Terms), then a keyed accessor after them
        puma::JointMemo::Terms terms = memo.at(q);
        if (k > 0) {  // and the q before beside it (the residual watch's previous reading), both valid
          const Vec6& before = qs[k - 1];
          puma::JointMemo::Terms last = memo.also(before);
          EXPECT_TRUE(same(last.mass_matrix(), puma::abbrev_mass_matrix(before))) << k;
          EXPECT_TRUE(same(last.gravity(), puma::abbrev_gravity(before))) << k;
          EXPECT_TRUE(same(last.coriolis_terms().k, puma::abbrev_coriolis_terms(puma::joint_trig(before)).k)) << k;
        }
        EXPECT_TRUE(same(terms.mass_inverse(), puma::spd_inverse(m))) << k;
        EXPECT_TRUE(same(terms.gravity(), g)) << k;
        EXPECT_TRUE(same(terms.pose(), p)) << k;
        EXPECT_TRUE(same(terms.coriolis_terms().k, cor.k)) << k;
        EXPECT_TRUE(same(terms.trig(), t)) << k;
        EXPECT_TRUE(same(terms.frames(), f)) << k;
        EXPECT_TRUE(same(terms.mass_matrix(), m)) << k;
        EXPECT_TRUE(same(memo.gravity(q), g)) << k;
        break;
      }
    }
  }
}
