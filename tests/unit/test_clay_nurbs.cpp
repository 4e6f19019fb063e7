// NURBS volume evaluation (host_tools/clay/nurbs_volume): against the book's worked example, a
// hand-computed rational case, an exact quarter-annulus, affine reproduction on a Greville lattice,
// an independent Cox-de Boor evaluation, and finite differences for the derivatives.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "host_tools/clay/nurbs_volume.hpp"
#include "tests/support/nurbs_reference.hpp"

namespace {

using clay::Knots;
using clay::NurbsVolume;
using Eigen::Vector3d;

// A random clamped knot vector with non-uniform interior knots (one of them doubled when possible).
Knots random_knots(std::mt19937& rng, int n_ctrl, int p) {
  std::uniform_real_distribution<double> d(0.05, 0.95);
  std::vector<double> interior(static_cast<size_t>(n_ctrl - p - 1));
  for (auto& k : interior) k = d(rng);
  std::sort(interior.begin(), interior.end());
  if (interior.size() >= 2 && p >= 2) interior[1] = interior[0];  // a double knot (C^(p-2))
  Knots U(static_cast<size_t>(p + 1), 0.0);
  U.insert(U.end(), interior.begin(), interior.end());
  U.insert(U.end(), static_cast<size_t>(p + 1), 1.0);
  return U;
}

struct Pair {
  NurbsVolume vol;
  clay_ref::Volume ref;
};

// A random rational volume: jittered lattice, weights in [0.5, 2].
Pair random_volume(std::mt19937& rng, std::array<int, 3> deg, std::array<int, 3> n) {
  std::array<Knots, 3> U;
  for (size_t d = 0; d < 3; ++d) U[d] = random_knots(rng, n[d], deg[d]);
  std::uniform_real_distribution<double> jit(-0.3, 0.3), wd(0.5, 2.0);
  std::vector<Vector3d> P;
  std::vector<double> W;
  for (int i = 0; i < n[0]; ++i)
    for (int j = 0; j < n[1]; ++j)
      for (int k = 0; k < n[2]; ++k) {
        P.push_back(Vector3d(i + jit(rng), j + jit(rng), k + jit(rng)) * 0.01);
        W.push_back(wd(rng));
      }
  return {NurbsVolume(deg, U, P, W), clay_ref::make_volume(deg, U, P, W)};
}

TEST(ClayNurbs, BasisMatchesPieglTillerExample) {
  // The NURBS Book, Ex. 2.3 / 2.4: U = {0,0,0,1,2,3,4,4,5,5,5}, p = 2, u = 5/2 lies in span 4;
  // N_{2,2} = 1/8, N_{3,2} = 6/8, N_{4,2} = 1/8 and the derivatives -1/2, 0, 1/2.
  const Knots U{0, 0, 0, 1, 2, 3, 4, 4, 5, 5, 5};
  const int n = static_cast<int>(U.size()) - 2 - 2;  // last control point index
  ASSERT_EQ(clay::find_span(n, 2, 2.5, U), 4);
  double N[3];
  clay::basis_funs(4, 2.5, 2, U, N);
  EXPECT_NEAR(N[0], 1.0 / 8, 1e-15);
  EXPECT_NEAR(N[1], 6.0 / 8, 1e-15);
  EXPECT_NEAR(N[2], 1.0 / 8, 1e-15);
  double D[3 * 3];
  clay::ders_basis_funs(4, 2.5, 2, 2, U, D);
  EXPECT_NEAR(D[3 + 0], -0.5, 1e-15);
  EXPECT_NEAR(D[3 + 1], 0.0, 1e-15);
  EXPECT_NEAR(D[3 + 2], 0.5, 1e-15);
  // Second derivatives of a quadratic over uniform spans: 1, -2, 1.
  EXPECT_NEAR(D[6 + 0], 1.0, 1e-14);
  EXPECT_NEAR(D[6 + 1], -2.0, 1e-14);
  EXPECT_NEAR(D[6 + 2], 1.0, 1e-14);
  // Span search at the domain ends and on a double knot.
  EXPECT_EQ(clay::find_span(n, 2, 0.0, U), 2);
  EXPECT_EQ(clay::find_span(n, 2, 5.0, U), n);
  EXPECT_EQ(clay::find_span(n, 2, 4.0, U), 7);
}

TEST(ClayNurbs, BasisAgreesWithCoxDeBoorEverywhere) {
  std::mt19937 rng(1);
  for (int p = 1; p <= clay::kMaxDegree; ++p) {
    const int n_ctrl = p + 5;
    const Knots U = random_knots(rng, n_ctrl, p);
    for (int s = 0; s <= 200; ++s) {
      const double u = s / 200.0;
      const int span = clay::find_span(n_ctrl - 1, p, u, U);
      double N[clay::kMaxDegree + 1];
      clay::basis_funs(span, u, p, U, N);
      double sum = 0.0;
      for (int i = 0; i < n_ctrl; ++i) {
        const double expect = clay_ref::cox_de_boor(i, p, u, U);
        const int local = i - (span - p);
        const double got = (local >= 0 && local <= p) ? N[local] : 0.0;  // outside the span: zero
        EXPECT_NEAR(got, expect, 1e-13) << "p=" << p << " u=" << u << " i=" << i;
        sum += got;
      }
      EXPECT_NEAR(sum, 1.0, 1e-13);
    }
  }
}

TEST(ClayNurbs, HandComputedTrilinearRational) {
  // Degree 1 in each direction on the unit cube's corners, weight 2 at the origin corner. At the
  // centre every N_ijk = 1/8, so S = (2 * 0 + sum of the other seven corners) / (2 + 7) = (4,4,4)/9.
  const Knots U{0, 0, 1, 1};
  std::vector<Vector3d> P;
  std::vector<double> W;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) {
        P.emplace_back(i, j, k);
        W.push_back(i + j + k == 0 ? 2.0 : 1.0);
      }
  const NurbsVolume v({1, 1, 1}, {U, U, U}, P, W);
  const Vector3d s = v.evaluate({0.5, 0.5, 0.5});
  EXPECT_NEAR(s.x(), 4.0 / 9.0, 1e-15);
  EXPECT_NEAR(s.y(), 4.0 / 9.0, 1e-15);
  EXPECT_NEAR(s.z(), 4.0 / 9.0, 1e-15);
  // Corners interpolate their control points.
  EXPECT_LT((v.evaluate({1, 1, 1}) - Vector3d(1, 1, 1)).norm(), 1e-15);
  EXPECT_LT((v.evaluate({0, 0, 0}) - Vector3d(0, 0, 0)).norm(), 1e-15);
  // Quotient rule by hand at the centre: S_u = (A_u w - A w_u) / w^2 with A = sum N W P and
  // w = sum N W. There N_ijk = 1/8 and dN_ijk/du = -1/4 (i = 0) or +1/4 (i = 1), so
  // w = 9/8, w_u = (-(2 + 1 + 1 + 1) + 4) / 4 = -1/4, A.x = 4/8, A_u.x = 4/4 = 1, A.y = 4/8,
  // A_u.y = (2 - 2)/4 = 0: S_u.x = (9/8 + 1/8) / (81/64) = 80/81, S_u.y = (1/8) / (81/64) = 8/81.
  const NurbsVolume::Jet j = v.jet({0.5, 0.5, 0.5});
  EXPECT_NEAR(j.Su.x(), 80.0 / 81.0, 1e-14);
  // A_u.y = (1/4)(sum over i=1 corners of y - sum over i=0 corners of (w y)) = (1/4)(2 - 2) = 0;
  // S_u.y = (0 * 9/8 - 4/8 * (-1/4)) / (81/64) = (1/8) * 64/81 = 8/81.
  EXPECT_NEAR(j.Su.y(), 8.0 / 81.0, 1e-14);
}

TEST(ClayNurbs, QuarterAnnulusIsExact) {
  // A rational quadratic in u with weights (1, sqrt(2)/2, 1) is an exact circular arc: the volume
  // between radii 1 and 2 (linear in v) and heights 0..0.5 (linear in w) has |S_xy| = 1 + v.
  const Knots Uq{0, 0, 0, 1, 1, 1}, Ul{0, 0, 1, 1};
  const Vector3d arc[3] = {{1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const double wa[3] = {1.0, std::sqrt(0.5), 1.0};
  std::vector<Vector3d> P;
  std::vector<double> W;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) {
        P.push_back((1.0 + j) * arc[i] + Vector3d(0, 0, 0.5 * k));
        W.push_back(wa[i]);
      }
  const NurbsVolume v({2, 1, 1}, {Uq, Ul, Ul}, P, W);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> d(0.0, 1.0);
  for (int t = 0; t < 500; ++t) {
    const Vector3d uvw(d(rng), d(rng), d(rng));
    const Vector3d s = v.evaluate(uvw);
    EXPECT_NEAR(std::hypot(s.x(), s.y()), 1.0 + uvw[1], 1e-14);
    EXPECT_NEAR(s.z(), 0.5 * uvw[2], 1e-15);
  }
}

TEST(ClayNurbs, AffineImageOfGrevilleLatticeReproducesTheMap) {
  // Linear precision: with control points A xi + b at the Greville abscissae and equal weights
  // (any value), S(u) = A u + b for any degrees and knots; S_u etc. are A's columns, and every
  // second derivative vanishes.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-1.0, 1.0), u01(0.0, 1.0);
  const std::array<std::array<int, 3>, 3> degrees{{{3, 2, 1}, {2, 2, 2}, {5, 1, 3}}};
  for (const auto& deg : degrees) {
    const std::array<int, 3> n{deg[0] + 4, deg[1] + 3, deg[2] + 5};
    std::array<Knots, 3> U;
    std::array<std::vector<double>, 3> xi;
    for (size_t k = 0; k < 3; ++k) {
      U[k] = random_knots(rng, n[k], deg[k]);
      xi[k] = clay::greville(U[k], deg[k]);
    }
    Eigen::Matrix3d A;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) A(r, c) = d(rng);
    const Vector3d b(d(rng), d(rng), d(rng));
    std::vector<Vector3d> P;
    for (const double a : xi[0])
      for (const double bb : xi[1])
        for (const double c : xi[2]) P.push_back(A * Vector3d(a, bb, c) + b);
    const std::vector<double> W(P.size(), 2.5);
    const NurbsVolume v(deg, U, P, W);
    for (int t = 0; t < 200; ++t) {
      const Vector3d uvw(u01(rng), u01(rng), u01(rng));
      EXPECT_LT((v.evaluate(uvw) - (A * uvw + b)).norm(), 1e-13);
      NurbsVolume::Derivatives D;
      v.derivatives(uvw, 2, D);
      EXPECT_LT((D.at(1, 0, 0) - A.col(0)).norm(), 1e-12);
      EXPECT_LT((D.at(0, 1, 0) - A.col(1)).norm(), 1e-12);
      EXPECT_LT((D.at(0, 0, 1) - A.col(2)).norm(), 1e-12);
      EXPECT_LT(D.at(2, 0, 0).norm() + D.at(1, 1, 0).norm() + D.at(0, 1, 1).norm() + D.at(0, 0, 2).norm(), 1e-10);
    }
  }
  // The box helper is such a volume.
  const NurbsVolume box = clay::make_box_volume({3, 2, 3}, {8, 4, 9}, {-0.05, -0.14, -0.05}, {0.1, 0.04, 0.1});
  EXPECT_LT((box.evaluate({0.3, 1.0, 0.7}) - Vector3d(-0.02, -0.10, 0.02)).norm(), 1e-15);
}

TEST(ClayNurbs, EvaluationAgreesWithIndependentSumOverAllControlPoints) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (const auto& deg : {std::array<int, 3>{1, 2, 3}, std::array<int, 3>{3, 3, 2}, std::array<int, 3>{4, 1, 2}}) {
    const Pair pr = random_volume(rng, deg, {deg[0] + 4, deg[1] + 3, deg[2] + 2});
    for (int t = 0; t < 100; ++t) {
      const Vector3d uvw(u01(rng), u01(rng), u01(rng));
      EXPECT_LT((pr.vol.evaluate(uvw) - clay_ref::evaluate(pr.ref, uvw)).norm(), 1e-14);
    }
    // The domain's corners and faces.
    for (const Vector3d& uvw : {Vector3d(0, 0, 0), Vector3d(1, 1, 1), Vector3d(1, 0.5, 0), Vector3d(0.25, 1, 0.75)})
      EXPECT_LT((pr.vol.evaluate(uvw) - clay_ref::evaluate(pr.ref, uvw)).norm(), 1e-14);
    // The rational basis row is the non-zero part of the independent row.
    NurbsVolume::BasisRow row;
    const Vector3d uvw(0.37, 0.61, 0.13);
    pr.vol.rational_basis(uvw, row);
    const std::vector<double> R = clay_ref::rational_row(pr.ref, uvw);
    std::vector<double> dense(R.size(), 0.0);
    for (size_t t = 0; t < row.index.size(); ++t) dense[static_cast<size_t>(row.index[t])] += row.value[t];
    for (size_t t = 0; t < R.size(); ++t) EXPECT_NEAR(dense[t], R[t], 1e-15);
  }
}

TEST(ClayNurbs, DerivativesAgreeWithFiniteDifferences) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u01(0.1, 0.9);
  const Pair pr = random_volume(rng, {3, 2, 3}, {7, 5, 6});
  const NurbsVolume& v = pr.vol;
  const double h = 1e-6;
  for (int t = 0; t < 100; ++t) {
    const Vector3d uvw(u01(rng), u01(rng), u01(rng));
    NurbsVolume::Derivatives D;
    v.derivatives(uvw, 3, D);
    EXPECT_LT((D.at(0, 0, 0) - v.evaluate(uvw)).norm(), 1e-15);
    for (int dir = 0; dir < 3; ++dir) {
      const Vector3d e = Vector3d::Unit(dir) * h;
      const Vector3d fd = (v.evaluate(uvw + e) - v.evaluate(uvw - e)) / (2 * h);
      const Vector3d an = D.at(dir == 0, dir == 1, dir == 2);
      EXPECT_LT((fd - an).norm(), 1e-7 * (1.0 + an.norm())) << "dir " << dir;
      // Higher orders: central differences of the analytic lower-order derivatives.
      NurbsVolume::Derivatives Dp, Dm;
      v.derivatives(uvw + e, 2, Dp);
      v.derivatives(uvw - e, 2, Dm);
      const int a = dir == 0, b = dir == 1, c = dir == 2;
      for (const auto& o : {std::array<int, 3>{1, 0, 0}, std::array<int, 3>{0, 1, 0}, std::array<int, 3>{0, 0, 1},
                            std::array<int, 3>{1, 1, 0}, std::array<int, 3>{0, 1, 1}, std::array<int, 3>{2, 0, 0}}) {
        if (o[0] + o[1] + o[2] + 1 > 3) continue;
        const Vector3d fd2 = (Dp.at(o[0], o[1], o[2]) - Dm.at(o[0], o[1], o[2])) / (2 * h);
        const Vector3d an2 = D.at(o[0] + a, o[1] + b, o[2] + c);
        EXPECT_LT((fd2 - an2).norm(), 1e-5 * (1.0 + an2.norm()));
      }
    }
    const NurbsVolume::Jet j = v.jet(uvw);
    EXPECT_EQ(j.Su, D.at(1, 0, 0));
    EXPECT_EQ(j.Sw, D.at(0, 0, 1));
  }
}

TEST(ClayNurbs, RejectsInvalidDefinitions) {
  const Knots U{0, 0, 1, 1};
  std::vector<Vector3d> P(8, Vector3d::Zero());
  std::vector<double> W(8, 1.0);
  EXPECT_NO_THROW(NurbsVolume({1, 1, 1}, {U, U, U}, P, W));
  EXPECT_THROW(NurbsVolume({1, 1, 1}, {U, U, Knots{0, 0, 0.5, 1, 1}}, P, W), std::invalid_argument);  // count
  EXPECT_THROW(NurbsVolume({1, 1, 1}, {U, U, Knots{0, 1, 0, 1}}, P, W), std::invalid_argument);  // decreasing
  EXPECT_THROW(NurbsVolume({1, 1, 1}, {U, U, U}, P, std::vector<double>(8, 0.0)), std::invalid_argument);
  EXPECT_THROW(NurbsVolume({1, 1, 1}, {U, U, U}, std::vector<Vector3d>(7), W), std::invalid_argument);
  EXPECT_THROW(NurbsVolume({9, 1, 1}, {Knots(20, 0.0), U, U}, P, W), std::invalid_argument);
  // Not clamped: end knots of multiplicity 1 with degree 2.
  EXPECT_THROW(NurbsVolume({2, 1, 1}, {Knots{0, 0.2, 0.4, 0.6, 0.8, 1.0}, U, U}, std::vector<Vector3d>(12),
                           std::vector<double>(12, 1.0)),
               std::invalid_argument);
}

}  // namespace
