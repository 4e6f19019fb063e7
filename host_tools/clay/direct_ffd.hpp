// Direct free-form deformation (dissertation section 5.3.2, eq. 5.9-5.10; Hsu, Hughes & Kaufman
// 1992): move points of the volume, given by their parameters, to targets and solve for the
// control-point displacement of minimum norm.
//
// With the weights fixed, S(u) = sum R_i(u) P_i, so a point moves by dS = sum R_i dP_i: one row of
// B per constraint (eq. 5.9), the same B for x, y and z. Eq. 5.10 writes the pseudo-inverse as
// (B^T B)^-1 B^T, which exists only for an over-determined B; the system here is under-determined
// (few constraints, many control points), and B^T B is singular. The Moore-Penrose pseudo-inverse,
// computed by a complete orthogonal decomposition with a rank threshold, gives the minimum-norm
// solution in every case: exact when the constraints are consistent, least squares when they are
// not (two constraints at one point with different targets), and a rank it reports.
// Control points outside every constraint's support have zero columns in B, so only the union of
// the supports is assembled; the others keep dP = 0, which the minimum-norm solution gives anyway.
#pragma once

#include <Eigen/Dense>
#include <span>
#include <vector>

#include "host_tools/clay/nurbs_volume.hpp"

namespace clay {

struct PointConstraint {
  Eigen::Vector3d uvw;     // parameters of the point on the volume
  Eigen::Vector3d target;  // where it must go, m
};

struct FfdSolution {
  std::vector<int> index;   // control points that move
  Eigen::MatrixX3d delta;   // their displacements, m (one row per index)
  int rank = 0;             // numerical rank of B
  int n_constraints = 0;
  double residual_m = 0.0;  // largest |B dP - dS| over the constraints (0 when consistent)
};

class DirectFfd {
 public:
  // Singular values below rcond * the largest are treated as zero (rank-deficient B).
  explicit DirectFfd(double rcond = 1e-10) : rcond_(rcond) {}

  // Solves for the minimum-norm displacement; does not change the volume.
  const FfdSolution& solve(const NurbsVolume& vol, std::span<const PointConstraint> constraints);
  // Adds a solution's displacements to the volume's control points.
  static void apply(NurbsVolume& vol, const FfdSolution& sol);
  // solve + apply; returns the solution.
  const FfdSolution& deform(NurbsVolume& vol, std::span<const PointConstraint> constraints);

 private:
  double rcond_;
  FfdSolution sol_;
  NurbsVolume::BasisRow row_;
  std::vector<int> slot_;  // control point -> column of B, -1 when not in any support
  Eigen::MatrixXd B_;
  Eigen::MatrixX3d dS_;
};

}  // namespace clay
