// Direct FFD (host_tools/clay/direct_ffd, dissertation eq. 5.9-5.10): the constrained points reach
// their targets exactly, and the displacement is the minimum-norm one, compared with an
// independent least-norm solution dP = B^T (B B^T)^-1 dS built from the Cox-de Boor reference over
// every control point.
#include <gtest/gtest.h>

#include <random>

#include "host_tools/clay/direct_ffd.hpp"
#include "tests/support/nurbs_reference.hpp"

namespace {

using clay::DirectFfd;
using clay::NurbsVolume;
using clay::PointConstraint;
using Eigen::MatrixXd;
using Eigen::Vector3d;

struct Fixture {
  NurbsVolume vol;
  clay_ref::Volume ref;
};

// A rational volume with non-uniform weights (so the rows of B are rational).
Fixture make_fixture() {
  const std::array<int, 3> deg{3, 2, 3}, n{7, 4, 6};
  std::array<clay::Knots, 3> U;
  for (size_t d = 0; d < 3; ++d) U[d] = clay::clamped_uniform_knots(n[d], deg[d]);
  U[0][5] = 0.45;  // non-uniform interior knot
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> wd(0.6, 1.8);
  std::vector<Vector3d> P;
  std::vector<double> W;
  for (int i = 0; i < n[0]; ++i)
    for (int j = 0; j < n[1]; ++j)
      for (int k = 0; k < n[2]; ++k) {
        P.emplace_back(0.01 * i, 0.01 * j, 0.01 * k);
        W.push_back(wd(rng));
      }
  return {NurbsVolume(deg, U, P, W), clay_ref::make_volume(deg, U, P, W)};
}

// The full m x N matrix B of eq. 5.9 from the reference.
MatrixXd dense_B(const clay_ref::Volume& ref, const std::vector<PointConstraint>& cs) {
  MatrixXd B(static_cast<Eigen::Index>(cs.size()), static_cast<Eigen::Index>(ref.P.size()));
  for (size_t r = 0; r < cs.size(); ++r) {
    const std::vector<double> row = clay_ref::rational_row(ref, cs[r].uvw);
    for (size_t c = 0; c < row.size(); ++c) B(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = row[c];
  }
  return B;
}

// The solver's displacement as a dense N x 3 matrix (zeros for untouched points).
MatrixXd dense_dP(const clay::FfdSolution& s, size_t n_points) {
  MatrixXd d = MatrixXd::Zero(static_cast<Eigen::Index>(n_points), 3);
  for (size_t t = 0; t < s.index.size(); ++t) d.row(s.index[t]) = s.delta.row(static_cast<Eigen::Index>(t));
  return d;
}

void expect_targets_reached(const NurbsVolume& v, const std::vector<PointConstraint>& cs, double tol) {
  for (const auto& c : cs) EXPECT_LT((v.evaluate(c.uvw) - c.target).norm(), tol);
}

TEST(ClayFfd, SinglePointMovesExactlyWithMinimumNorm) {
  Fixture f = make_fixture();
  const Vector3d uvw(0.42, 1.0, 0.55);
  const Vector3d s0 = f.vol.evaluate(uvw);
  const std::vector<PointConstraint> cs{{uvw, s0 + Vector3d(0.001, -0.004, 0.0005)}};
  DirectFfd ffd;
  const clay::FfdSolution sol = ffd.solve(f.vol, cs);
  EXPECT_EQ(sol.rank, 1);
  EXPECT_EQ(sol.index.size(), 4u * 3u * 4u);  // the support of one point: (p+1)(q+1)(r+1)
  // Independent least-norm solution over all control points.
  const MatrixXd B = dense_B(f.ref, cs);
  MatrixXd dS(1, 3);
  dS.row(0) = (cs[0].target - clay_ref::evaluate(f.ref, uvw)).transpose();
  const MatrixXd ref_dP = B.transpose() * (B * B.transpose()).inverse() * dS;
  EXPECT_LT((dense_dP(sol, f.ref.P.size()) - ref_dP).cwiseAbs().maxCoeff(), 1e-15);
  DirectFfd::apply(f.vol, sol);
  expect_targets_reached(f.vol, cs, 1e-15);
  EXPECT_LT(sol.residual_m, 1e-15);
}

TEST(ClayFfd, SeveralSimultaneousConstraints) {
  Fixture f = make_fixture();
  // Four points with overlapping supports on the top face and one inside, each with its own target.
  std::vector<PointConstraint> cs;
  const Vector3d at[5] = {{0.3, 1.0, 0.3}, {0.5, 1.0, 0.35}, {0.4, 1.0, 0.6}, {0.7, 1.0, 0.5}, {0.5, 0.4, 0.5}};
  const Vector3d mv[5] = {{0, -0.003, 0}, {0.001, -0.002, 0}, {0, 0.001, -0.001}, {-0.002, 0, 0.002}, {0, 0, 0.001}};
  for (int i = 0; i < 5; ++i) cs.push_back({at[i], f.vol.evaluate(at[i]) + mv[i]});
  DirectFfd ffd;
  const clay::FfdSolution sol = ffd.deform(f.vol, cs);
  EXPECT_EQ(sol.rank, 5);
  expect_targets_reached(f.vol, cs, 1e-14);
  const MatrixXd B = dense_B(f.ref, cs);
  MatrixXd dS(5, 3);
  for (int i = 0; i < 5; ++i) dS.row(i) = mv[i].transpose();
  const MatrixXd ref_dP = B.transpose() * (B * B.transpose()).ldlt().solve(dS);
  EXPECT_LT((dense_dP(sol, f.ref.P.size()) - ref_dP).cwiseAbs().maxCoeff(), 1e-14);
  // Minimality: any other exact solution (ref + a null-space direction of B) is longer.
  Eigen::FullPivLU<MatrixXd> lu(B);
  const MatrixXd null = lu.kernel();
  ASSERT_GT(null.cols(), 0);
  for (int c = 0; c < std::min<int>(5, static_cast<int>(null.cols())); ++c) {
    const MatrixXd other = ref_dP + 1e-4 * null.col(c) * Eigen::RowVector3d(1, 1, 1);
    EXPECT_LT((B * other - dS).norm(), 1e-12);
    EXPECT_GT(other.norm(), dense_dP(sol, f.ref.P.size()).norm());
  }
  // Control points outside every support did not move.
  for (size_t i = 0; i < f.ref.P.size(); ++i)
    if (B.col(static_cast<Eigen::Index>(i)).cwiseAbs().maxCoeff() == 0.0) {
      EXPECT_EQ(f.vol.point(static_cast<int>(i)), f.ref.P[i]);
    }
}

TEST(ClayFfd, RankDeficientDuplicateConstraintIsHandled) {
  // The same point constrained twice to the same target: B has two equal rows, B B^T is singular
  // and the normal equations of eq. 5.10 fail; the pseudo-inverse reports rank 2 of 3 and the
  // result equals the least-norm solution without the duplicate.
  Fixture f = make_fixture();
  const Vector3d a(0.35, 1.0, 0.4), b(0.6, 1.0, 0.55);
  const Vector3d ta = f.vol.evaluate(a) + Vector3d(0, -0.002, 0), tb = f.vol.evaluate(b) + Vector3d(0, -0.001, 0);
  const std::vector<PointConstraint> dup{{a, ta}, {b, tb}, {a, ta}};
  const std::vector<PointConstraint> uniq{{a, ta}, {b, tb}};
  DirectFfd ffd;
  const clay::FfdSolution sol = ffd.solve(f.vol, dup);
  EXPECT_EQ(sol.rank, 2);
  EXPECT_LT(sol.residual_m, 1e-15);
  const MatrixXd B = dense_B(f.ref, uniq);
  MatrixXd dS(2, 3);
  dS.row(0) = (ta - f.vol.evaluate(a)).transpose();
  dS.row(1) = (tb - f.vol.evaluate(b)).transpose();
  const MatrixXd ref_dP = B.transpose() * (B * B.transpose()).inverse() * dS;
  EXPECT_LT((dense_dP(sol, f.ref.P.size()) - ref_dP).cwiseAbs().maxCoeff(), 1e-14);
  DirectFfd::apply(f.vol, sol);
  expect_targets_reached(f.vol, uniq, 1e-15);
}

TEST(ClayFfd, InconsistentConstraintsGiveTheLeastSquaresCompromise) {
  // One point asked to go to two places: the pseudo-inverse sends it to the mean, and the residual
  // is half the disagreement.
  Fixture f = make_fixture();
  const Vector3d a(0.5, 1.0, 0.5);
  const Vector3d s0 = f.vol.evaluate(a);
  const std::vector<PointConstraint> cs{{a, s0 + Vector3d(0, -0.004, 0)}, {a, s0 + Vector3d(0, -0.002, 0)}};
  DirectFfd ffd;
  const clay::FfdSolution sol = ffd.deform(f.vol, cs);
  EXPECT_EQ(sol.rank, 1);
  EXPECT_NEAR(sol.residual_m, 0.001, 1e-15);
  EXPECT_LT((f.vol.evaluate(a) - (s0 + Vector3d(0, -0.003, 0))).norm(), 1e-15);
}

TEST(ClayFfd, NoConstraintsNoChange) {
  Fixture f = make_fixture();
  DirectFfd ffd;
  const clay::FfdSolution sol = ffd.deform(f.vol, {});
  EXPECT_TRUE(sol.index.empty());
  EXPECT_EQ(sol.rank, 0);
  for (int i = 0; i < f.vol.n_points(); ++i) EXPECT_EQ(f.vol.point(i), f.ref.P[static_cast<size_t>(i)]);
}

}  // namespace
