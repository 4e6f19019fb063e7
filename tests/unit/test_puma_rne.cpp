// The full RNE against an independent implementation (orocos KDL's ChainIdSolver_RNE) built from
// the same parameters, and the forward-dynamics helper against the RNE it inverts.
#include <gtest/gtest.h>

#include <kdl/chain.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <random>

#include "firmware/control/puma_rne.hpp"
#include "tests/support/puma_kdl_chain.hpp"

namespace puma = exo::control::puma;
using puma::Vec6;

namespace {

KDL::Chain make_chain() { return exo::test::make_puma_kdl_chain(); }

void to_kdl(const Vec6& v, KDL::JntArray& a) {
  for (int i = 0; i < 6; ++i) a(static_cast<unsigned>(i)) = v[i];
}

struct Sample {
  Vec6 q, qd, qdd;
};

std::vector<Sample> samples(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Sample> out;
  for (int k = 0; k < n; ++k) {
    Sample s;
    for (int i = 0; i < 6; ++i) {
      s.q[i] = puma::kJointMax_rad[static_cast<unsigned>(i)] * u(rng);
      s.qd[i] = 3.0 * u(rng);
      s.qdd[i] = 10.0 * u(rng);
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace

TEST(PumaRne, MatchesKdlRneTo1e9) {
  const KDL::Chain chain = make_chain();
  ASSERT_EQ(chain.getNrOfJoints(), 6u);
  KDL::ChainIdSolver_RNE solver(chain, KDL::Vector(0, 0, -puma::kGravity_mps2));
  puma::RneOptions opt;
  opt.motor_inertia = false;  // KDL has no rotor inertia
  double worst = 0.0;
  for (const Sample& s : samples(500, 1)) {
    KDL::JntArray q(6), qd(6), qdd(6), tau(6);
    to_kdl(s.q, q);
    to_kdl(s.qd, qd);
    to_kdl(s.qdd, qdd);
    KDL::Wrenches fext(chain.getNrOfSegments(), KDL::Wrench::Zero());
    ASSERT_GE(solver.CartToJnt(q, qd, qdd, fext, tau), 0);
    const Vec6 mine = puma::rne(s.q, s.qd, s.qdd, opt);
    for (int i = 0; i < 6; ++i) worst = std::max(worst, std::fabs(mine[i] - tau(i)));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(PumaRne, ToolWrenchMatchesKdl) {
  const KDL::Chain chain = make_chain();
  KDL::ChainIdSolver_RNE solver(chain, KDL::Vector(0, 0, -puma::kGravity_mps2));
  for (const Sample& s : samples(50, 2)) {
    puma::RneOptions opt;
    opt.motor_inertia = false;
    opt.tool_force_n = puma::Vec3(10.0, -20.0, 30.0);
    opt.tool_moment_nm = puma::Vec3(1.0, 2.0, -3.0);
    KDL::JntArray q(6), qd(6), qdd(6), tau(6);
    to_kdl(s.q, q);
    to_kdl(s.qd, qd);
    to_kdl(s.qdd, qdd);
    KDL::Wrenches fext(chain.getNrOfSegments(), KDL::Wrench::Zero());
    fext.back() = KDL::Wrench(KDL::Vector(10.0, -20.0, 30.0), KDL::Vector(1.0, 2.0, -3.0));
    ASSERT_GE(solver.CartToJnt(q, qd, qdd, fext, tau), 0);
    const Vec6 mine = puma::rne(s.q, s.qd, s.qdd, opt);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(mine[i], tau(i), 1e-9) << "joint " << i + 1;
  }
}

TEST(PumaRne, MotorInertiaAddsReflectedInertiaOnTheDiagonal) {
  const Vec6 q = (Vec6() << 0.1, -0.4, 0.7, 0.2, -0.9, 1.1).finished();
  const puma::Mat6 with = puma::mass_matrix(q, true), without = puma::mass_matrix(q, false);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      const double expect = i == j ? puma::reflected_inertia(i) : 0.0;
      EXPECT_NEAR(with(i, j) - without(i, j), expect, 1e-12);
    }
  }
  EXPECT_NEAR(puma::reflected_inertia(1), 4.754, 0.001);  // 409e-6 * 107.815^2
  EXPECT_TRUE(without.isApprox(without.transpose(), 1e-12));
}

TEST(PumaRne, ForwardDynamicsInvertsRne) {
  for (const Sample& s : samples(100, 3)) {
    const Vec6 tau = puma::rne(s.q, s.qd, s.qdd);
    Vec6 qdd;
    ASSERT_TRUE(puma::forward_dynamics(s.q, s.qd, tau, qdd));
    EXPECT_LT((qdd - s.qdd).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(PumaRne, SplitTermsAddUp) {
  for (const Sample& s : samples(20, 4)) {
    const Vec6 sum = puma::mass_matrix(s.q) * s.qdd + puma::coriolis(s.q, s.qd) + puma::gravity(s.q);
    EXPECT_LT((sum - puma::rne(s.q, s.qd, s.qdd)).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(PumaRne, GravityOfTheStretchedArm) {
  // q = 0: link 2 lies horizontal along x. Joint 2's static torque is the moment of every link
  // beyond it about joint 2's axis; check joint 1 carries none (vertical axis) and joint 2 a lot.
  const Vec6 g = puma::gravity(Vec6::Zero());
  EXPECT_NEAR(g[0], 0.0, 1e-12);
  EXPECT_GT(std::fabs(g[1]), 30.0);
}
