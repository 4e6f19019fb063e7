// Contact search (host_tools/clay/contact): nodal mapping + Newton finds the surface point under
// the finger on a box and on a warped rational volume; the normal is the face's outward normal.
#include <gtest/gtest.h>

#include <random>

#include "host_tools/clay/contact.hpp"
#include "host_tools/clay/direct_ffd.hpp"

namespace {

using clay::NurbsVolume;
using clay::SurfaceContact;
using Eigen::Vector3d;

NurbsVolume box() { return clay::make_box_volume({3, 2, 3}, {9, 4, 9}, {-0.05, -0.14, -0.05}, {0.1, 0.04, 0.1}); }

// The box with its control points jittered (laterally and in height) and random weights: the face
// is curved and its parametrisation no longer linear, so the nodal estimate is only first order.
NurbsVolume warped() {
  const NurbsVolume b = box();
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> j(-0.003, 0.003), w(0.7, 1.5);
  std::vector<Vector3d> P;
  std::vector<double> W;
  for (int i = 0; i < b.n_points(); ++i) {
    P.push_back(b.point(i) + Vector3d(j(rng), j(rng), j(rng)));
    W.push_back(w(rng));
  }
  return NurbsVolume({3, 2, 3}, {b.knots(0), b.knots(1), b.knots(2)}, P, W);
}

TEST(ClayContact, BoxTopIsFoundExactlyWithoutNewton) {
  const NurbsVolume v = box();
  const SurfaceContact c(v);
  for (const auto& xz : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.031, -0.017), Eigen::Vector2d(-0.0499, 0.0499)}) {
    const clay::ContactResult r = c.find(v, xz[0], xz[1]);
    ASSERT_TRUE(r.found);
    EXPECT_LT((r.point - Vector3d(xz[0], -0.10, xz[1])).norm(), 1e-13);
    EXPECT_LT((r.normal - Vector3d(0, 1, 0)).norm(), 1e-12);
    EXPECT_EQ(r.newton_iters, 0);  // the nodal map of an affine volume is already exact
    EXPECT_DOUBLE_EQ(r.uvw[1], 1.0);
  }
  EXPECT_FALSE(c.find(v, 0.06, 0.0).found);  // beside the block
  EXPECT_FALSE(c.find(v, 0.0, -0.07).found);
}

TEST(ClayContact, WarpedRationalVolumeConvergesFastAndAgreesWithTheVolume) {
  const NurbsVolume v = warped();
  const SurfaceContact coarse(v, {}, 5), fine(v, {}, 33);
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> d(-0.04, 0.04);
  double est_err_coarse = 0.0, est_err_fine = 0.0;
  for (int t = 0; t < 200; ++t) {
    const double x = d(rng), z = d(rng);
    const clay::ContactResult r = fine.find(v, x, z);
    ASSERT_TRUE(r.found) << x << " " << z;
    EXPECT_LT(r.lateral_error_m, 1e-10);
    EXPECT_LE(r.newton_iters, 3);  // quadratic convergence from a first-order start
    // The reported point is the volume's point at the reported parameters, on the top face.
    EXPECT_LT((v.evaluate(r.uvw) - r.point).norm(), 1e-15);
    EXPECT_DOUBLE_EQ(r.uvw[1], v.hi(1));
    // The normal is orthogonal to the face's tangents (finite differences) and points out (+y).
    const double h = 1e-6;
    const Vector3d tu = v.evaluate(r.uvw + Vector3d(h, 0, 0)) - v.evaluate(r.uvw - Vector3d(h, 0, 0));
    const Vector3d tw = v.evaluate(r.uvw + Vector3d(0, 0, h)) - v.evaluate(r.uvw - Vector3d(0, 0, h));
    EXPECT_LT(std::abs(r.normal.dot(tu.normalized())), 1e-6);
    EXPECT_LT(std::abs(r.normal.dot(tw.normalized())), 1e-6);
    EXPECT_GT(r.normal.y(), 0.9);
    EXPECT_NEAR(r.normal.norm(), 1.0, 1e-12);
    // The nodal-mapping estimate is first order: its error shrinks with the node spacing.
    const auto lat = [&v, &fine](const Eigen::Vector2d& ab) {
      const Vector3d s = v.evaluate(fine.uvw_of(v, ab[0], ab[1]));
      return Eigen::Vector2d(s.x(), s.z());
    };
    est_err_fine = std::max(est_err_fine, (lat(r.initial_ab) - Eigen::Vector2d(x, z)).norm());
    est_err_coarse = std::max(est_err_coarse, (lat(coarse.find(v, x, z, 0).initial_ab) - Eigen::Vector2d(x, z)).norm());
  }
  EXPECT_LT(est_err_fine, est_err_coarse / 4);
  EXPECT_GT(est_err_coarse, 1e-6);  // the warp is real: the estimate alone is not exact
}

TEST(ClayContact, RefreshFollowsADeformation) {
  NurbsVolume v = box();
  SurfaceContact c(v);
  clay::ContactResult r = c.find(v, 0.01, 0.02);
  ASSERT_TRUE(r.found);
  // Push the point under the finger 5 mm down and 1 mm sideways; after refresh the search finds
  // the moved surface under the same lateral position.
  const clay::PointConstraint pc{r.uvw, r.point + Vector3d(0.001, -0.005, 0)};
  clay::DirectFfd ffd;
  ffd.deform(v, std::span<const clay::PointConstraint>(&pc, 1));
  c.refresh(v);
  const clay::ContactResult r2 = c.find(v, 0.01, 0.02);
  ASSERT_TRUE(r2.found);
  EXPECT_LT(r2.lateral_error_m, 1e-10);
  EXPECT_LT(r2.point.y(), -0.1045);  // nearly the full dent: the point moved 1 mm sideways
  EXPECT_GT(r2.newton_iters, 0);
  const clay::ContactResult r3 = c.find(v, 0.011, 0.02);  // where the pushed point went
  EXPECT_NEAR(r3.point.y(), -0.105, 1e-9);
}

}  // namespace
