// The generated abbreviated model against the full RNE: the generator's parameters, and the
// torque error over the dissertation's circle (Fig. 2-14) and random joint trajectories.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "firmware/control/puma_abbrev_dynamics.hpp"
#include "firmware/control/puma_control.hpp"
#include "firmware/control/puma_kinematics.hpp"
#include "firmware/control/puma_rne.hpp"
#include "tests/support/puma_circle.hpp"

namespace puma = exo::control::puma;
using puma::Vec3;
using puma::Vec6;

namespace {

struct Point {
  Vec6 q, qd, qdd;
};

Vec6 abbrev_torque(const Point& p) {
  double s[6], c[6], qd[6], qdd[6], tau[6];
  for (int i = 0; i < 6; ++i) {
    s[i] = std::sin(p.q[i]);
    c[i] = std::cos(p.q[i]);
    qd[i] = p.qd[i];
    qdd[i] = p.qdd[i];
  }
  puma::abbrev::torque(s, c, qd, qdd, tau);
  return Eigen::Map<Vec6>(tau);
}

struct ErrorStats {
  Vec6 max_err = Vec6::Zero(), max_tau = Vec6::Zero();
  double pct(int i) const { return 100.0 * max_err[i] / max_tau[i]; }
  double pct_of_overall(int i) const { return 100.0 * max_err[i] / max_tau.maxCoeff(); }
  // The metric: max |tau_abbrev - tau_full| over samples and joints / max |tau_full|.
  double overall_pct() const { return 100.0 * max_err.maxCoeff() / max_tau.maxCoeff(); }
  void add(const Vec6& full, const Vec6& abbr) {
    max_err = max_err.cwiseMax((full - abbr).cwiseAbs());
    max_tau = max_tau.cwiseMax(full.cwiseAbs());
  }
  void print(const char* name) const {
    std::printf("%s\n  joint  max|tau| [N m]  max err [N m]  %% of joint max  %% of overall max\n", name);
    for (int i = 0; i < 6; ++i)
      std::printf("  %d      %10.4f     %10.5f     %8.3f        %8.3f\n", i + 1, max_tau[i], max_err[i], pct(i),
                  pct_of_overall(i));
  }
};

}  // namespace

// The circle of Fig. 2-14 (tests/support/puma_circle.hpp), sampled at 1 kHz over one revolution.
std::vector<Point> circle_trajectory() {
  std::vector<Point> pts;
  puma::Vec6 q = exo::test::puma_home();
  for (int k = 0; k < 1000; ++k) {
    bool ok = false;
    const puma::JointRef ref = exo::test::puma_circle_ref(k * 1e-3, q, &ok);
    EXPECT_TRUE(ok);
    q = ref.q;
    pts.push_back(Point{ref.q, ref.qd, ref.qdd});
  }
  return pts;
}

// Random smooth joint trajectories inside the joint limits, |qd| <= 1 rad/s, |qdd| <= 5 rad/s^2.
std::vector<Point> random_trajectories(int n_traj, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Point> pts;
  for (int tr = 0; tr < n_traj; ++tr) {
    double A[6][3], W[6][3], P[6][3], M[6];
    for (int i = 0; i < 6; ++i) {
      double sa = 0, saw = 0, saw2 = 0;
      for (int k = 0; k < 3; ++k) {
        A[i][k] = u(rng);
        W[i][k] = 0.3 + 4.7 * u(rng);
        P[i][k] = 2 * puma::kPi * u(rng);
        sa += A[i][k];
        saw += A[i][k] * W[i][k];
        saw2 += A[i][k] * W[i][k] * W[i][k];
      }
      const double lo = puma::kJointMin_rad[static_cast<unsigned>(i)], hi = puma::kJointMax_rad[static_cast<unsigned>(i)];
      const double scale = std::min({1.0 / saw, 5.0 / saw2, 0.5 * (hi - lo) / sa});
      for (int k = 0; k < 3; ++k) A[i][k] *= scale;
      const double amp = sa * scale;
      M[i] = lo + amp + (hi - lo - 2 * amp) * u(rng);
    }
    for (int s = 0; s < 1000; ++s) {
      const double t = s * 0.01;
      Point p;
      for (int i = 0; i < 6; ++i) {
        p.q[i] = M[i];
        p.qd[i] = p.qdd[i] = 0.0;
        for (int k = 0; k < 3; ++k) {
          p.q[i] += A[i][k] * std::sin(W[i][k] * t + P[i][k]);
          p.qd[i] += A[i][k] * W[i][k] * std::cos(W[i][k] * t + P[i][k]);
          p.qdd[i] -= A[i][k] * W[i][k] * W[i][k] * std::sin(W[i][k] * t + P[i][k]);
        }
      }
      pts.push_back(p);
    }
  }
  return pts;
}

TEST(PumaAbbrev, GeneratedFromTheSameParameters) {
  for (int i = 0; i < 6; ++i) {
    const unsigned u = static_cast<unsigned>(i);
    // Generated with the exoskeleton on link 6 (the rig's arm); Python's exact merge and the
    // constexpr double one agree to rounding.
    EXPECT_NEAR(puma::abbrev::kGenMass_kg[i], puma::kLoadedArm.mass_kg[u], 1e-15);
    EXPECT_NEAR(puma::abbrev::kGenDh[i][0] * puma::kPi / 2, puma::kDh[u].alpha_rad, 1e-15);
    EXPECT_EQ(puma::abbrev::kGenDh[i][1], puma::kDh[u].a_m);
    EXPECT_EQ(puma::abbrev::kGenDh[i][2], puma::kDh[u].d_m);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(puma::abbrev::kGenInertia_kgm2[i][k], puma::kLoadedArm.inertia_kgm2[u][static_cast<unsigned>(k)], 1e-17);
      EXPECT_NEAR(puma::abbrev::kGenCom_m[i][k], puma::kLoadedArm.com_m[u][static_cast<unsigned>(k)], 1e-17);
    }
  }
  EXPECT_TRUE(puma::abbrev::kGenMotorInertia);
  EXPECT_TRUE(puma::abbrev::kGenPayload);
  EXPECT_EQ(puma::abbrev::kGenTolerance, 0.01);
}

TEST(PumaAbbrev, StaticPoseGravityIsExact) {
  // The rule keeps every gravity coefficient (all >= 0.01 with g = 9.81 folded in).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int n = 0; n < 100; ++n) {
    Point p;
    for (int i = 0; i < 6; ++i) p.q[i] = u(rng);
    p.qd.setZero();
    p.qdd.setZero();
    EXPECT_LT((abbrev_torque(p) - puma::gravity(p.q)).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(PumaAbbrev, MassMatrixStaysPositiveDefinite) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int n = 0; n < 200; ++n) {
    double s[6], c[6], H[6][6];
    for (int i = 0; i < 6; ++i) {
      const double q = u(rng);
      s[i] = std::sin(q);
      c[i] = std::cos(q);
    }
    puma::abbrev::mass_matrix(puma::abbrev::trig_terms(s, c), H);
    puma::Mat6 Hm;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) Hm(i, j) = H[i][j];
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<puma::Mat6>(Hm).eigenvalues().minCoeff(), 0.1);
  }
}

// abbrev_mass_matrix(t) (the memo's M: one contiguous copy of the generated H, which is
// symmetric entry for entry) is abbrev::mass_matrix's H, bit for bit.
TEST(PumaAbbrev, MassMatrixIsTheGeneratedH) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int n = 0; n < 500; ++n) {
    Vec6 q;
    for (int i = 0; i < 6; ++i) q[i] = u(rng);
    const puma::JointTrig t = puma::joint_trig(q);
    double H[6][6];
    puma::abbrev::mass_matrix(puma::abbrev::trig_terms(t.s, t.c), H);
    const puma::Mat6 m = puma::abbrev_mass_matrix(t);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) ASSERT_EQ(std::memcmp(&m(i, j), &H[i][j], sizeof(double)), 0) << n << ": " << i << ", " << j;
  }
}

// C(q, qd) qd from the coefficients of q (abbrev_coriolis_terms: once per q, kept in the JointMemo,
// whose other entry the residual watch reads the next period) applied to several qd:
// abbrev_coriolis(q's trig, qd) bit for bit.
TEST(PumaAbbrev, CoriolisTermsAppliedAreTheCoriolisTorque) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int n = 0; n < 200; ++n) {
    Vec6 q;
    for (int i = 0; i < 6; ++i) q[i] = u(rng);
    const puma::JointTrig t = puma::joint_trig(q);
    const puma::CoriolisTerms k = puma::abbrev_coriolis_terms(t);
    for (int m = 0; m < 4; ++m) {
      Vec6 qd;
      for (int i = 0; i < 6; ++i) qd[i] = u(rng);
      const Vec6 a = puma::abbrev_coriolis(k, qd), b = puma::abbrev_coriolis(t, qd);
      ASSERT_EQ(std::memcmp(a.data(), b.data(), sizeof(double) * 6), 0) << n << ", " << m;
      // The double sum (two rows as one SSE2 pair) is the template's, term for term.
      double v[6], pair_sum[6], scalar_sum[6];
      for (int i = 0; i < 6; ++i) v[i] = qd[i];
      puma::abbrev::coriolis_apply(k.k, v, pair_sum);
      puma::abbrev::coriolis_apply<double>(k.k, v, scalar_sum);
      ASSERT_EQ(std::memcmp(pair_sum, scalar_sum, sizeof pair_sum), 0) << n << ", " << m;
    }
  }
}

TEST(PumaAbbrev, CircleTrajectoryError) {
  ErrorStats st;
  Vec6 max_qd = Vec6::Zero(), max_qdd = Vec6::Zero();
  for (const Point& p : circle_trajectory()) {
    st.add(puma::rne(p.q, p.qd, p.qdd), abbrev_torque(p));
    max_qd = max_qd.cwiseMax(p.qd.cwiseAbs());
    max_qdd = max_qdd.cwiseMax(p.qdd.cwiseAbs());
  }
  st.print("circle r = 0.1 m, 2 pi rad/s (Fig. 2-14)");
  for (int i = 0; i < 6; ++i) std::printf("  j%d max |qd| %.3f rad/s, max |qdd| %.3f rad/s^2\n", i + 1, max_qd[i], max_qdd[i]);
  // Armstrong's criterion: every joint's error under 1 % of the largest torque.
  for (int i = 0; i < 6; ++i) EXPECT_LT(st.pct_of_overall(i), 1.0) << "joint " << i + 1;
  // The yardstick (max error over samples and joints / max torque): 0.15 %; measured
  // 0.070 % in the product basis with rotor inertia and the payload (the harmonic basis gave
  // 0.445 % on the bare arm, docs/dynamics.md).
  std::printf("  overall: %.3f %%\n", st.overall_pct());
  EXPECT_LT(st.overall_pct(), 0.15);
  // Relative to each joint's own largest torque the wrist misses 1 %: its torques are about
  // 1 N m and the absolute 0.01 rule deletes coupling terms of up to 0.01 kg m^2 (see
  // docs/dynamics.md). With the payload on link 6 its couplings grow and joint 6 carries some of
  // them too. The measured figures, asserted so a change shows.
  const double bound[6] = {0.22, 0.05, 0.27, 2.4, 1.25, 1.7};
  for (int i = 0; i < 6; ++i) EXPECT_LT(st.pct(i), bound[i]) << "joint " << i + 1;
}

TEST(PumaAbbrev, RandomTrajectoryError) {
  ErrorStats st;
  for (const Point& p : random_trajectories(20, 13)) st.add(puma::rne(p.q, p.qd, p.qdd), abbrev_torque(p));
  st.print("random joint trajectories (|qd| <= 1 rad/s, |qdd| <= 5 rad/s^2)");
  for (int i = 0; i < 6; ++i) EXPECT_LT(st.pct_of_overall(i), 1.0) << "joint " << i + 1;
  std::printf("  overall: %.3f %%\n", st.overall_pct());
  EXPECT_LT(st.overall_pct(), 0.15);  // measured 0.122 %
  const double bound[6] = {0.35, 0.14, 0.47, 2.6, 1.15, 2.5};
  for (int i = 0; i < 6; ++i) EXPECT_LT(st.pct(i), bound[i]) << "joint " << i + 1;
}

// The fixed-point build's extra error over the double abbreviated model. Bound: each of the
// ~460 operations rounds by at most 2^-17 relative to its operand scale, sin/cos carry 2e-5, and
// the inputs are rounded to 2^-16; the largest sums (joint 2: ~30 terms of up to 50 N m) make
// a few 1e-3 N m (measured: 1.3e-3 N m on joint 2). Asserted at 0.005 N m.
TEST(PumaAbbrev, FixedPointExtraErrorIsBounded) {
  double worst[6] = {0, 0, 0, 0, 0, 0};
  auto check = [&](const std::vector<Point>& pts) {
    for (const Point& p : pts) {
      const Vec6 d = (puma::abbrev_torque_q16(p.q, p.qd, p.qdd) - abbrev_torque(p)).cwiseAbs();
      for (int i = 0; i < 6; ++i) worst[i] = std::max(worst[i], d[i]);
    }
  };
  check(circle_trajectory());
  check(random_trajectories(5, 14));
  std::printf("q16_16 vs double abbreviated model, max |diff| [N m]:");
  for (int i = 0; i < 6; ++i) std::printf(" %.5f", worst[i]);
  std::printf("\n");
  for (int i = 0; i < 6; ++i) EXPECT_LT(worst[i], 0.005) << "joint " << i + 1;
}
