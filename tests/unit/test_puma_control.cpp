// Computed torque (eq. 3.2), the joint PD modes, saturation and velocity limits, the velocity
// estimator, F/T conditioning and the admittance modes (eq. 3.6-3.9, 3.11), each against the
// closed-form result it implements.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <iterator>
#include <random>

#include "firmware/control/all_finite.hpp"
#include "firmware/control/puma_admittance.hpp"
#include "firmware/control/puma_control.hpp"
#include "firmware/control/puma_kinematics.hpp"
#include "firmware/control/puma_loop.hpp"
#include "firmware/control/puma_mat3.hpp"
#include "firmware/core/clamp.hpp"

namespace puma = exo::control::puma;
using puma::Mat3;
using puma::Mat6;
using puma::Vec3;
using puma::Vec6;

namespace {
Vec6 q0() { return (Vec6() << 0.1, -0.4, 0.6, 0.2, 0.8, -0.3).finished(); }
Vec6 v6(double a, double b, double c, double d, double e, double f) { return (Vec6() << a, b, c, d, e, f).finished(); }
}  // namespace

TEST(PumaComputedTorque, OnTheReferenceItIsTheModelsInverseDynamics) {
  puma::JointMemo memo;
  puma::JointRef ref{q0(), v6(0.3, -0.2, 0.4, 0.5, -0.1, 0.2), v6(1, -2, 0.5, 3, 1, -1)};
  puma::CtConfig cfg;
  cfg.torque_max_nm = Vec6::Constant(1e6);
  cfg.friction_compensation = false;
  cfg.mode = puma::CtMode::kComputedTorqueFull;
  puma::ComputedTorque full(cfg);
  EXPECT_LT((full.update(ref, ref.q, ref.qd, memo).tau_nm - puma::rne(ref.q, ref.qd, ref.qdd)).norm(), 1e-12);
  cfg.mode = puma::CtMode::kComputedTorqueAbbrev;
  puma::ComputedTorque abbr(cfg);
  EXPECT_LT((abbr.update(ref, ref.q, ref.qd, memo).tau_nm - puma::abbrev_torque(ref.q, ref.qd, ref.qdd)).norm(), 1e-12);
}

// The response watch's M^-1 (spd_inverse, by Cholesky): the LU inverse within rounding at poses
// over the joint range, M M^-1 = I, both for the abbreviated M (joint 6 decoupled: the 5 x 5
// block's inverse) and for M with joint 6 coupled to the others (the 6 x 6 factor); a matrix that
// is not positive definite gets the LU inverse.
TEST(PumaSpdInverse, IsTheInverseOfTheMassMatrix) {
  for (int k = 0; k < 100; ++k) {
    Vec6 q;
    for (int j = 0; j < 6; ++j) q[j] = 3.0 * std::sin(1.7 * k + 0.9 * j + 0.3 * k * j);
    puma::Mat6 H = puma::abbrev_mass_matrix(q);
    ASSERT_EQ(H(5, 0), 0.0);
    if (k % 2 == 1)
      for (int j = 0; j < 5; ++j) H(5, j) = H(j, 5) = 0.01 * (j + 1) * std::cos(q[j]);
    const puma::Mat6 inv = puma::spd_inverse(H);
    const puma::Mat6 lu = H.inverse();
    EXPECT_LT((inv - lu).cwiseAbs().maxCoeff(), 1e-12 * lu.cwiseAbs().maxCoeff()) << k;
    EXPECT_LT((H * inv - puma::Mat6::Identity()).cwiseAbs().maxCoeff(), 1e-13) << k;
    EXPECT_EQ(inv, inv.transpose());
  }
  puma::Mat6 indefinite = puma::Mat6::Identity();
  indefinite(2, 2) = -4.0;
  EXPECT_EQ(puma::spd_inverse(indefinite), indefinite.inverse());
}

// all_finite (the controllers' input checks) answers what Eigen's allFinite() answers: every
// coefficient finite. Each position of a 3-, 6- and 3 x 3 value set in turn to +-inf, NaN, the
// largest and smallest doubles, +-0 and a subnormal, over random finite backgrounds.
TEST(AllFinite, IsEigensAllFinite) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double specials[] = {kInf,
                             -kInf,
                             std::numeric_limits<double>::quiet_NaN(),
                             -std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::max(),
                             -std::numeric_limits<double>::max(),
                             std::numeric_limits<double>::min(),
                             std::numeric_limits<double>::denorm_min(),
                             0.0,
                             -0.0,
                             1e300};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  int checked = 0;
  auto check = [&](auto x) {
    for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = u(rng);
    EXPECT_TRUE(exo::control::all_finite(x));
    for (Eigen::Index i = 0; i < x.size(); ++i)
      for (const double v : specials) {
        auto y = x;
        y(i) = v;
        EXPECT_EQ(exo::control::all_finite(y), y.allFinite()) << "position " << i << " value " << v;
        if constexpr (decltype(y)::IsVectorAtCompileTime) {
          EXPECT_EQ(exo::control::all_finite(y.template head<3>()), y.template head<3>().allFinite());
        }
        ++checked;
      }
  };
  for (int rep = 0; rep < 20; ++rep) {
    check(Vec3());
    check(Vec6());
    check(Mat3());
  }
  EXPECT_EQ(checked, 20 * (3 + 6 + 9) * 11);
  Vec6 two = Vec6::Zero();
  two[1] = kInf;
  two[4] = -kInf;  // two infinities of opposite sign: still not finite
  EXPECT_FALSE(exo::control::all_finite(two));
}

// mat3's products (inline, rows 0 and 1 as one packet) are Eigen's, bit for bit: A B, A v, A^T v
// and A^T B on 100,000 random matrices and vectors over six decades.
TEST(Mat3, ProductsAreEigensBitForBit) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), e(-3.0, 3.0);
  const auto r = [&] { return u(rng) * std::pow(10.0, e(rng)); };
  const auto same = [](const auto& x, const auto& y) { return std::memcmp(x.data(), y.data(), sizeof(double) * x.size()) == 0; };
  for (int n = 0; n < 100000; ++n) {
    Mat3 a, b;
    Vec3 v;
    for (int i = 0; i < 9; ++i) {
      a(i) = r();
      b(i) = r();
    }
    for (int i = 0; i < 3; ++i) v[i] = r();
    const Mat3 ab = a * b, atb = a.transpose() * b;
    const Vec3 av = a * v, atv = a.transpose() * v;
    ASSERT_TRUE(same(puma::mat3::mul(a, b), ab)) << n;
    ASSERT_TRUE(same(puma::mat3::mul(a, v), av)) << n;
    ASSERT_TRUE(same(puma::mat3::mul_t(a, v), atv)) << n;
    ASSERT_TRUE(same(puma::mat3::mul_t(a, b), atb)) << n;
  }
}

// The computed torque's sum from the memo's terms (abbrev_torque of H, C qd, g: two rows at a time)
// is the generated model's torque (abbrev::torque: each row's sum in order), bit for bit.
TEST(PumaAbbrevTorque, FromTheTermsItIsTheModelsTorqueBitForBit) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int n = 0; n < 2000; ++n) {
    Vec6 q, qd, qdd;
    for (int i = 0; i < 6; ++i) {
      q[i] = u(rng);
      qd[i] = u(rng);
      qdd[i] = 20.0 * u(rng);
    }
    const puma::JointTrig t = puma::joint_trig(q);
    const Vec6 want = puma::abbrev_torque(t, qd, qdd);
    const Vec6 got = puma::abbrev_torque(puma::abbrev_mass_matrix(t), puma::abbrev_coriolis(puma::abbrev_coriolis_terms(t), qd),
                                         puma::abbrev_gravity(t), qdd);
    ASSERT_EQ(std::memcmp(got.data(), want.data(), sizeof(double) * 6), 0) << n;
  }
}

// The memo's M^-1 is spd_inverse of the model's M at each q, bit for bit, whether q repeats
// (the encoders read the same counts) or moves.
TEST(PumaSpdInverse, TheMemosIsSpdInverseOfTheMassMatrix) {
  puma::JointMemo memo;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  Vec6 q = q0();
  for (int n = 0; n < 2000; ++n) {
    if (n % 3 != 0)
      for (int i = 0; i < 6; ++i) q[i] = u(rng);
    const Mat6 want = puma::spd_inverse(puma::abbrev_mass_matrix(q));
    const Mat6& got = memo.mass_inverse(q);
    ASSERT_EQ(std::memcmp(got.data(), want.data(), sizeof(double) * 36), 0) << n;
    ASSERT_EQ(std::memcmp(memo.mass_matrix(q).data(), puma::abbrev_mass_matrix(q).data(), sizeof(double) * 36), 0) << n;
  }
}

TEST(PumaComputedTorque, OuterLoopIsEq32) {
  puma::JointMemo memo;
  // tau = H (qdd_d + Kv ed + Kp e) + C + G: with the full model, H^-1 (tau - bias) gives back
  // the commanded acceleration.
  puma::CtConfig cfg;
  cfg.mode = puma::CtMode::kComputedTorqueFull;
  cfg.torque_max_nm = Vec6::Constant(1e6);
  cfg.friction_compensation = false;
  puma::ComputedTorque ct(cfg);
  const puma::JointRef ref{q0(), v6(0.2, 0.1, 0, 0, 0, 0), v6(0.5, 0, 0, 0, 0, 0)};
  const Vec6 q = q0() + v6(0.01, -0.02, 0.005, 0.01, 0, -0.01);
  const Vec6 qd = v6(0.1, 0.1, -0.1, 0, 0.2, 0);
  const Vec6 tau = ct.update(ref, q, qd, memo).tau_nm;
  Vec6 qdd;
  ASSERT_TRUE(puma::forward_dynamics(q, qd, tau, qdd));
  const Vec6 want = ref.qdd + cfg.kv_per_s.cwiseProduct(ref.qd - qd) + cfg.kp_per_s2.cwiseProduct(ref.q - q);
  EXPECT_LT((qdd - want).cwiseAbs().maxCoeff(), 1e-9);
}

// friction_feedforward (two joints per SSE2 pair, its gains folded at compile time) is the model's
// formula joint by joint, bit for bit: viscous G G qd plus the Coulomb level (Pos or -Neg, times
// |G|) times the ramp clamp(qd / ramp, -1, 1), or the sign of qd without a ramp; for speeds
// inside, at and beyond the ramp, signed zeros, infinities and NaN.
TEST(PumaComputedTorque, FrictionFeedForwardIsTheFormulaBitForBit) {
  const auto formula = [](const Vec6& qd, double ramp_radps) {
    Vec6 f;
    for (unsigned u = 0; u < 6; ++u) {
      const double g = puma::kGearRatio[u], x = qd[u];
      const double ramp = ramp_radps > 0.0 ? exo::clamp_between(-1.0, 1.0, x / ramp_radps) : (x > 0 ? 1.0 : -1.0);
      const double coul = (ramp >= 0.0 ? puma::kMotorCoulombPos[u] : -puma::kMotorCoulombNeg[u]) * std::fabs(g);
      f[u] = puma::kMotorViscous[u] * g * g * x + coul * ramp;
    }
    return f;
  };
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const double special[] = {0.0, -0.0, 0.05, -0.05, 0.049999999999999996, 1e-300, -1e-300, inf, -inf, nan};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::uniform_int_distribution<int> pick(0, 3 * static_cast<int>(std::size(special)));
  for (int n = 0; n < 20000; ++n) {
    Vec6 qd;
    for (int i = 0; i < 6; ++i) {
      const int k = pick(rng);
      qd[i] = k < static_cast<int>(std::size(special)) ? special[k] : u(rng);
    }
    for (const double ramp : {0.05, 0.3, 0.0, -1.0, nan}) {
      const Vec6 got = puma::friction_feedforward(qd, ramp), want = formula(qd, ramp);
      ASSERT_EQ(std::memcmp(got.data(), want.data(), sizeof(double) * 6), 0) << n << ", " << ramp;
    }
  }
}

TEST(PumaComputedTorque, FrictionFeedForwardIsTheModelAwayFromRest) {
  puma::JointMemo memo;
  // Beyond the ramp it is puma::friction exactly; inside it the Coulomb part scales linearly.
  const Vec6 fast = v6(0.3, -0.2, 0.5, -1.0, 0.7, 0.1);
  EXPECT_LT((puma::friction_feedforward(fast, 0.05) - puma::friction(fast)).norm(), 1e-12);
  const Vec6 slow = Vec6::Constant(0.01);
  const Vec6 ff = puma::friction_feedforward(slow, 0.05);
  const double coul1 = 0.395 * 62.6111;
  EXPECT_NEAR(ff[0], 1.48e-3 * 62.6111 * 62.6111 * 0.01 + 0.2 * coul1, 1e-9);
  EXPECT_EQ(puma::friction_feedforward(Vec6::Zero(), 0.05), Vec6::Zero());
  // Computed torque adds it on the reference velocity.
  puma::CtConfig cfg;
  cfg.torque_max_nm = Vec6::Constant(1e6);
  puma::ComputedTorque with(cfg);
  cfg.friction_compensation = false;
  puma::ComputedTorque without(cfg);
  const puma::JointRef ref{q0(), fast, Vec6::Zero()};
  EXPECT_LT((with.update(ref, q0(), fast, memo).tau_nm - without.update(ref, q0(), fast, memo).tau_nm - puma::friction(fast)).norm(),
            1e-9);
}

TEST(PumaComputedTorque, SaturatesAndCounts) {
  puma::JointMemo memo;
  puma::ComputedTorque ct;
  puma::JointRef ref{q0() + Vec6::Constant(1.0), Vec6::Zero(), Vec6::Zero()};
  const puma::CtOutput out = ct.update(ref, q0(), Vec6::Zero(), memo);
  EXPECT_TRUE(out.saturated);
  for (int i = 0; i < 6; ++i) EXPECT_LE(std::fabs(out.tau_nm[i]), puma::kTorqueMax_nm[static_cast<unsigned>(i)]);
  EXPECT_DOUBLE_EQ(std::fabs(out.tau_nm[1]), puma::kTorqueMax_nm[1]);
  EXPECT_EQ(ct.saturation_count(), 1u);
}

TEST(PumaComputedTorque, ReferenceSpeedIsClippedAndOverspeedFlagged) {
  puma::JointMemo memo;
  puma::CtConfig cfg;
  cfg.mode = puma::CtMode::kJointPd;
  cfg.torque_max_nm = Vec6::Constant(1e6);
  puma::ComputedTorque ct(cfg);
  puma::JointRef ref{q0(), Vec6::Zero(), Vec6::Zero()};
  ref.qd[2] = 10.0;  // above the 3 rad/s limit
  const puma::CtOutput out = ct.update(ref, q0(), Vec6::Zero(), memo);
  EXPECT_TRUE(out.velocity_limited);
  EXPECT_NEAR(out.tau_nm[2], cfg.pd_kd_nms_per_rad[2] * puma::kVelocityMax_radps[2], 1e-9);
  EXPECT_FALSE(out.overspeed);
  Vec6 qd = Vec6::Zero();
  qd[0] = 1.3 * puma::kVelocityMax_radps[0];
  EXPECT_TRUE(ct.update(ref, q0(), qd, memo).overspeed);
  EXPECT_EQ(ct.overspeed_count(), 1u);
}

TEST(PumaComputedTorque, NonFiniteInputGivesZeroTorqueAndAFault) {
  puma::JointMemo memo;
  puma::ComputedTorque ct;
  Vec6 q = q0();
  q[3] = std::nan("");
  const puma::CtOutput out = ct.update(puma::JointRef{q0(), Vec6::Zero(), Vec6::Zero()}, q, Vec6::Zero(), memo);
  EXPECT_TRUE(out.overspeed);
  EXPECT_EQ(out.tau_nm, Vec6::Zero());
}

TEST(PumaComputedTorque, JointPdModes) {
  puma::JointMemo memo;
  puma::CtConfig cfg;
  cfg.mode = puma::CtMode::kJointPd;
  puma::ComputedTorque pd(cfg);
  const puma::JointRef ref{q0() + Vec6::Constant(0.01), Vec6::Constant(0.1), Vec6::Zero()};
  const Vec6 want = cfg.pd_kp_nm_per_rad * 0.01 + cfg.pd_kd_nms_per_rad * 0.1;
  EXPECT_LT((pd.update(ref, q0(), Vec6::Zero(), memo).tau_nm - want).norm(), 1e-9);
  pd.set_mode(puma::CtMode::kJointPdGravity);
  EXPECT_LT((pd.update(ref, q0(), Vec6::Zero(), memo).tau_nm - want - puma::gravity(q0())).norm(), 1e-9);
}

TEST(PumaVelocityEstimator, ConvergesToTheRampRate) {
  puma::VelocityEstimator est(50.0);
  const Vec6 rate = v6(0.5, -1.0, 2.0, 0.0, 0.3, -0.3);
  for (int k = 0; k < 200; ++k) est.update(rate * (k * 3e-3), 3e-3);
  EXPECT_LT((est.velocity() - rate).norm(), 1e-9);
}

TEST(PumaFtConditioner, RemovesBiasAndGripWeightAtAnyPose) {
  puma::FtConfig cfg;
  cfg.grip_mass_kg = 0.4;
  cfg.grip_com_m = Vec3(0.0, 0.0, 0.05);
  cfg.deadband_force_n = 0.5;
  puma::FtConditioner ft(cfg);
  const Vec3 bias_f(1.5, -2.0, 0.7), bias_t(0.1, 0.05, -0.02);
  auto reading = [&](const Mat3& R06, const Vec3& hand_base) {
    const Vec3 g = R06.transpose() * Vec3(0, 0, -0.4 * 9.81);
    const Vec3 f = bias_f + g + R06.transpose() * hand_base;
    const Vec3 t = bias_t + Vec3(0, 0, 0.05).cross(g);
    return std::array<double, 6>{f.x(), f.y(), f.z(), t.x(), t.y(), t.z()};
  };
  const Mat3 R1 = puma::forward(q0()).R;
  ASSERT_TRUE(ft.capture_bias(reading(R1, Vec3::Zero()), R1));
  const Mat3 R2 = puma::forward(q0() + v6(0.3, 0.2, -0.4, 1.0, 0.5, -0.7)).R;
  puma::Wrench w;
  ASSERT_TRUE(ft.hand_wrench_base(reading(R2, Vec3(3.0, -4.0, 12.0)), R2, w));
  EXPECT_LT((w.force_n - Vec3(3.0, -4.0, 12.0)).norm(), 1e-9);
  EXPECT_LT(w.torque_nm.norm(), 1e-9);
  // Inside the dead-band: nothing; just above: the full force (no offset).
  ASSERT_TRUE(ft.hand_wrench_base(reading(R2, Vec3(0.0, 0.3, 0.3)), R2, w));
  EXPECT_EQ(w.force_n, Vec3::Zero());
  ASSERT_TRUE(ft.hand_wrench_base(reading(R2, Vec3(0.0, 0.0, 0.6)), R2, w));
  EXPECT_NEAR(w.force_n.z(), 0.6, 1e-9);
  // Bad readings are refused and counted.
  auto bad = reading(R2, Vec3::Zero());
  bad[1] = std::nan("");
  EXPECT_FALSE(ft.hand_wrench_base(bad, R2, w));
  bad[1] = 1e4;
  EXPECT_FALSE(ft.hand_wrench_base(bad, R2, w));
  EXPECT_EQ(ft.fault_count(), 2u);
}

TEST(PumaAdmittance, AccelerationModeIntegratesFOverM) {
  puma::AdmittanceConfig cfg;
  cfg.mass_kg = Vec3::Constant(5.0);
  cfg.velocity_max_mps = Vec3::Constant(10.0);
  puma::Admittance adm(cfg);
  const Vec3 x0(0.5, 0.1, 0.3);
  adm.engage(x0);
  const double dt = 3e-3;
  const Vec3 F(10.0, -5.0, 2.5);
  const int n = 100;
  for (int k = 0; k < n; ++k) adm.update(F, x0, dt);
  const double t = n * dt;
  const Vec3 a = F / 5.0;
  EXPECT_LT((adm.target().a - a).norm(), 1e-12);
  EXPECT_LT((adm.target().v - a * t).norm(), 1e-12);
  // Semi-implicit Euler: x = a dt^2 n (n + 1) / 2.
  EXPECT_LT((adm.target().x - x0 - a * dt * dt * n * (n + 1) / 2).norm(), 1e-12);
}

TEST(PumaAdmittance, VelocityLimitAndWeight) {
  puma::AdmittanceConfig cfg;
  cfg.mass_kg = Vec3::Constant(5.0);
  cfg.gravity_z_mps2 = -puma::kGravity_mps2;
  puma::Admittance adm(cfg);
  adm.engage(Vec3::Zero());
  // Holding m g: the weight is balanced, nothing moves.
  for (int k = 0; k < 100; ++k) adm.update(Vec3(0, 0, 5.0 * 9.81), Vec3::Zero(), 3e-3);
  EXPECT_LT(adm.target().x.norm(), 1e-12);
  // Let go: it falls, at most 0.5 m/s (the dissertation's z limit).
  for (int k = 0; k < 200; ++k) adm.update(Vec3::Zero(), Vec3::Zero(), 3e-3);
  EXPECT_DOUBLE_EQ(adm.target().v.z(), -0.5);
  EXPECT_EQ(adm.target().a.z(), 0.0);  // clipped: no further acceleration asked for
}

TEST(PumaAdmittance, PlasticWallStopsTheObject) {
  puma::AdmittanceConfig cfg;
  cfg.mass_kg = Vec3::Constant(10.0);
  cfg.wall_count = 1;
  cfg.walls[0].normal = Vec3::UnitY();
  cfg.walls[0].offset_m = 0.1;
  puma::Admittance adm(cfg);
  adm.engage(Vec3(0.4, 0.0, 0.2));
  for (int k = 0; k < 1000; ++k) {
    adm.update(Vec3(0, 20.0, 0), Vec3::Zero(), 3e-3);
    ASSERT_LE(adm.target().x.y(), 0.1 + 1e-12);
  }
  EXPECT_NEAR(adm.target().x.y(), 0.1, 1e-12);
  EXPECT_EQ(adm.target().v.y(), 0.0);
  EXPECT_TRUE(adm.target().in_contact);
  // Pulling back leaves the wall at once.
  adm.update(Vec3(0, -20.0, 0), Vec3::Zero(), 3e-3);
  EXPECT_LT(adm.target().v.y(), 0.0);
}

TEST(PumaAdmittance, SpringDamperWallPushesBack) {
  puma::AdmittanceConfig cfg;
  cfg.mass_kg = Vec3::Constant(10.0);
  cfg.mass_damping_n_s_per_m = Vec3::Constant(50.0);
  cfg.wall_count = 1;
  cfg.walls[0].offset_m = 0.1;
  cfg.walls[0].reaction = true;
  cfg.walls[0].k_n_per_m = 375.0;
  puma::Admittance adm(cfg);
  adm.engage(Vec3::Zero());
  for (int k = 0; k < 4000; ++k) adm.update(Vec3(0, 30.0, 0), Vec3::Zero(), 3e-3);
  // The object sank in by F/k; the robot's target stays on the wall.
  EXPECT_NEAR(adm.target().wall_force_n.y(), -30.0, 0.1);
  EXPECT_NEAR(adm.target().x.y(), 0.1, 1e-12);
  // Released, the reaction pushes the object back out of the wall.
  for (int k = 0; k < 200; ++k) adm.update(Vec3::Zero(), Vec3::Zero(), 3e-3);
  EXPECT_LT(adm.target().x.y(), 0.1);
}

TEST(PumaAdmittance, VelocityModeIsRateControl) {
  puma::AdmittanceConfig cfg;
  cfg.mode = puma::AdmittanceMode::kVelocity;
  cfg.damping_n_s_per_m = Vec3::Constant(100.0);
  puma::Admittance adm(cfg);
  adm.engage(Vec3::Zero());
  for (int k = 0; k < 10; ++k) adm.update(Vec3(20.0, 0, -10.0), Vec3::Zero(), 3e-3);
  EXPECT_LT((adm.target().v - Vec3(0.2, 0, -0.1)).norm(), 1e-12);
  EXPECT_LT((adm.target().x - Vec3(0.2, 0, -0.1) * 0.03).norm(), 1e-12);
  EXPECT_EQ(adm.target().a, Vec3::Zero());
}

TEST(PumaAdmittance, PositionModeAndItsDualLoop) {
  puma::AdmittanceConfig cfg;
  cfg.mode = puma::AdmittanceMode::kPosition;
  cfg.stiffness_n_per_m = Vec3::Constant(5e4);  // 500 N/cm
  puma::Admittance adm(cfg);
  adm.engage(Vec3::Zero());
  const Vec3 x(0.5, 0.1, 0.2);
  adm.update(Vec3(10.0, 0, 0), x, 3e-3);
  EXPECT_LT((adm.target().x - x - Vec3(2e-4, 0, 0)).norm(), 1e-15);
  EXPECT_EQ(adm.target().v, Vec3::Zero());
  // Dual loop: the force is sampled on every third position update only.
  cfg.mode = puma::AdmittanceMode::kPositionDualLoop;
  puma::Admittance dual(cfg);
  dual.engage(Vec3::Zero());
  const double forces[6] = {10, 20, 30, 40, 50, 60};
  const double used[6] = {10, 10, 10, 40, 40, 40};
  for (int k = 0; k < 6; ++k) {
    dual.update(Vec3(forces[k], 0, 0), x, 3e-3);
    EXPECT_NEAR(dual.target().x.x() - x.x(), used[k] / 5e4, 1e-15) << k;
  }
}

TEST(PumaAdmittance, TargetToJointReference) {
  const Vec6 q = q0();
  const puma::Pose p = puma::forward(q);
  puma::CartesianTarget tgt;
  tgt.x = p.p + Vec3(0.01, -0.02, 0.015);
  tgt.v = Vec3(0.1, 0.2, -0.1);
  tgt.a = Vec3(1.0, 0.0, 0.5);
  puma::JointRef ref;
  ASSERT_EQ(puma::cartesian_to_joint_ref(tgt, p.R, q, ref), puma::KinFault::kNone);
  EXPECT_LT((puma::forward(ref.q).p - tgt.x).norm(), 1e-9);
  const Vec6 tw = puma::jacobian(ref.q) * ref.qd;
  EXPECT_LT((tw.head<3>() - tgt.v).norm(), 1e-9);
  EXPECT_LT(tw.tail<3>().norm(), 1e-9);  // orientation held
  const Vec6 acc = puma::jacobian(ref.q) * ref.qdd + puma::jacobian_dot_qd(ref.q, ref.qd);
  EXPECT_LT((acc.head<3>() - tgt.a).norm(), 1e-8);
}

// Rotational admittance (eq. 3.5), against the analytic solutions of Euler's equations.
// A constant torque about a principal axis from rest: w = N / I t exactly (the gyroscopic term
// vanishes), and the semi-implicit orientation turns by sum w_k dt = N / I dt^2 n (n + 1) / 2.
TEST(PumaRotationalAdmittance, ConstantTorqueAboutAPrincipalAxis) {
  puma::AdmittanceConfig cfg;
  cfg.rotation = true;
  cfg.inertia_kgm2 = Vec3(0.05, 0.08, 0.1);
  cfg.angular_velocity_max_radps = 10.0;
  puma::Admittance adm(cfg);
  const Mat3 R0 = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  adm.engage(Vec3::Zero());
  adm.engage_rotation(R0);
  const double dt = 3e-3, N = 0.2;
  const int n = 300;
  const Vec3 torque_base = R0 * Vec3(0.0, N, 0.0);  // about the body's y axis
  for (int k = 0; k < n; ++k) adm.update(Vec3::Zero(), Vec3::Zero(), dt, torque_base);
  const double w = N / 0.08 * n * dt;
  EXPECT_NEAR((R0.transpose() * adm.target().w - Vec3(0, w, 0)).norm(), 0.0, 1e-12);
  const double angle = N / 0.08 * dt * dt * n * (n + 1) / 2.0;
  const Mat3 expect = R0 * Eigen::AngleAxisd(angle, Vec3::UnitY()).toRotationMatrix();
  EXPECT_LT((adm.target().R - expect).norm(), 1e-9) << angle;
  EXPECT_LT((adm.target().alpha - torque_base / 0.08).norm(), 1e-9);
  EXPECT_EQ(adm.target().x, Vec3::Zero());  // a torque does not move the position
}

// Torque-free symmetric top, I1 = I2 != I3: in the body the angular velocity precesses about the
// symmetry axis at Omega = (I3 - I1) / I1 w3, |w| and w3 constant.
TEST(PumaRotationalAdmittance, TorqueFreeSymmetricTopPrecesses) {
  const Vec3 I(0.1, 0.1, 0.05);
  const double w3 = 0.8, wp = 0.3, Om = (I.z() - I.x()) / I.x() * w3;
  Vec3 w(wp, 0.0, w3);
  const double dt = 3e-3;
  double worst = 0.0;
  for (int k = 1; k <= 2000; ++k) {  // 6 s, 0.38 precession cycles
    w = puma::euler_rigid_body_step(w, I, Vec3::Zero(), 0.0, dt);
    const double t = k * dt;
    worst = std::max(worst, (w - Vec3(wp * std::cos(Om * t), wp * std::sin(Om * t), w3)).norm());
  }
  EXPECT_LT(worst, 1e-9);
}

// Through the whole admittance: after a torque pulse about a skew axis the body spins freely
// and its angular momentum in the base frame, R I w_body, is conserved.
TEST(PumaRotationalAdmittance, FreeSpinConservesAngularMomentum) {
  puma::AdmittanceConfig cfg;
  cfg.rotation = true;
  cfg.inertia_kgm2 = Vec3(0.04, 0.07, 0.1);
  cfg.angular_velocity_max_radps = 10.0;
  puma::Admittance adm(cfg);
  adm.engage(Vec3::Zero());
  adm.engage_rotation(Mat3::Identity());
  const double dt = 3e-3;
  for (int k = 0; k < 50; ++k) adm.update(Vec3::Zero(), Vec3::Zero(), dt, Vec3(0.15, -0.09, 0.12));
  auto momentum = [&] {
    const Mat3& R = adm.target().R;
    const Vec3 wb = R.transpose() * adm.target().w;
    return Vec3(R * cfg.inertia_kgm2.cwiseProduct(wb));
  };
  const Vec3 L0 = momentum();
  ASSERT_GT(adm.target().w.norm(), 0.5);
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    adm.update(Vec3::Zero(), Vec3::Zero(), dt);
    worst = std::max(worst, (momentum() - L0).norm() / L0.norm());
    EXPECT_LT((adm.target().R.transpose() * adm.target().R - Mat3::Identity()).norm(), 1e-12);
  }
  std::printf("free spin, 3 s: largest relative change of the angular momentum %.2e\n", worst);
  EXPECT_LT(worst, 2e-3);
}

TEST(PumaRotationalAdmittance, AngularSpeedIsLimitedAndOffHoldsTheOrientation) {
  puma::AdmittanceConfig cfg;
  cfg.rotation = true;
  puma::Admittance adm(cfg);
  adm.engage(Vec3::Zero());
  adm.engage_rotation(Mat3::Identity());
  for (int k = 0; k < 500; ++k) adm.update(Vec3::Zero(), Vec3::Zero(), 3e-3, Vec3(0, 0, 2.0));
  EXPECT_NEAR(adm.target().w.norm(), cfg.angular_velocity_max_radps, 1e-12);
  adm.config().rotation = false;
  const Mat3 R = adm.target().R;
  for (int k = 0; k < 10; ++k) adm.update(Vec3::Zero(), Vec3::Zero(), 3e-3, Vec3(0, 0, 2.0));
  EXPECT_EQ(adm.target().R, R);
  EXPECT_EQ(adm.target().w, Vec3::Zero());
}

// A loop with the rotational admittance (I = 0.05 kg m^2 about every axis), engaged at q0()
// with no load on the F/T.
puma::PumaLoop rotating_loop() {
  puma::PumaLoopConfig cfg;
  cfg.admittance.rotation = true;
  cfg.admittance.inertia_kgm2 = Vec3::Constant(0.05);
  puma::PumaLoop loop(cfg);
  EXPECT_TRUE(loop.engage(q0(), {0, 0, 0, 0, 0, 0}));
  return loop;
}

// A new scene switching the rotation on or off while engaged: the orientation does not jump.
TEST(PumaRotationalAdmittance, SwitchingRotationWhileEngagedKeepsTheOrientation) {
  puma::PumaLoop loop = rotating_loop();
  const Vec6 q = q0();
  const puma::Pose p0 = puma::forward(q);
  const Vec3 N_s = p0.R.transpose() * Vec3(0.0, 0.0, 0.5);
  Vec6 qr = q;
  for (int k = 0; k < 30; ++k) {
    ASSERT_EQ(loop.step(qr, {0, 0, 0, N_s.x(), N_s.y(), N_s.z()}, true, 3e-3).kin, puma::KinFault::kNone);
    qr = loop.reference().q;
  }
  const Mat3 turned = puma::forward(qr).R;
  ASSERT_GT((turned - p0.R).norm(), 0.05);  // it did turn
  puma::AdmittanceConfig off = loop.admittance().config();
  off.rotation = false;
  loop.reconfigure_admittance(off);
  ASSERT_EQ(loop.step(qr, {0, 0, 0, N_s.x(), N_s.y(), N_s.z()}, true, 3e-3).kin, puma::KinFault::kNone);
  qr = loop.reference().q;
  EXPECT_LT((puma::forward(qr).R - turned).norm(), 0.02) << "held where the body was, not back at engage";
  // On again: the body starts at rest from the held orientation.
  puma::AdmittanceConfig on = off;
  on.rotation = true;
  loop.reconfigure_admittance(on);
  ASSERT_EQ(loop.step(qr, {0, 0, 0, 0, 0, 0}, true, 3e-3).kin, puma::KinFault::kNone);
  EXPECT_LT((puma::forward(loop.reference().q).R - puma::forward(qr).R).norm(), 1e-6);
}

// In the loop: the hand's torque on the F/T (sensor frame) turns the joint reference's tool
// orientation about the torque's base axis; the position stays.
TEST(PumaRotationalAdmittance, TheLoopTurnsTheToolWithTheHandsTorque) {
  puma::PumaLoop loop = rotating_loop();
  const Vec6 q = q0();
  const puma::Pose p0 = puma::forward(q);
  const Vec3 N_base(0.0, 0.0, 0.5);
  const Vec3 N_s = p0.R.transpose() * N_base;  // R_6s = I: the sensor's axes are frame 6's
  const std::array<double, 6> ft{0, 0, 0, N_s.x(), N_s.y(), N_s.z()};
  Vec6 qr = q;
  const double dt = 3e-3;
  const int n = 30;  // 0.9 rad/s at the end: under the 1 rad/s limit
  for (int k = 0; k < n; ++k) {
    ASSERT_EQ(loop.step(qr, ft, true, dt).kin, puma::KinFault::kNone) << k;
    qr = loop.reference().q;  // a perfect arm, so the F/T's frame turns with the tool
  }
  const puma::Pose p = puma::forward(loop.reference().q);
  EXPECT_LT((p.p - p0.p).norm(), 1e-9);
  // The turn about base z: sum w_k dt with w_k = N / I k dt (the torque stays along base z).
  const double angle = 0.5 / 0.05 * dt * dt * n * (n + 1) / 2.0;
  const Mat3 expect = Eigen::AngleAxisd(angle, Vec3::UnitZ()).toRotationMatrix() * p0.R;
  EXPECT_LT((p.R - expect).norm(), 1e-6) << angle;
  const Vec6 tw = puma::jacobian(loop.reference().q) * loop.reference().qd;
  EXPECT_LT((tw.tail<3>() - Vec3(0, 0, 0.5 / 0.05 * n * dt)).norm(), 1e-9);
}
