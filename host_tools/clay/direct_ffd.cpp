#include "host_tools/clay/direct_ffd.hpp"

#include <cmath>

namespace clay {

const FfdSolution& DirectFfd::solve(const NurbsVolume& vol, std::span<const PointConstraint> constraints) {
  const int m = static_cast<int>(constraints.size());
  sol_.index.clear();
  sol_.n_constraints = m;
  slot_.assign(static_cast<size_t>(vol.n_points()), -1);
  // Columns: the union of the constraints' supports, in first-seen order.
  for (const auto& c : constraints) {
    vol.rational_basis(c.uvw, row_);
    for (const int idx : row_.index) {
      if (slot_[static_cast<size_t>(idx)] < 0) {
        slot_[static_cast<size_t>(idx)] = static_cast<int>(sol_.index.size());
        sol_.index.push_back(idx);
      }
    }
  }
  const int n = static_cast<int>(sol_.index.size());
  B_.setZero(m, n);
  dS_.resize(m, 3);
  for (int r = 0; r < m; ++r) {
    const auto& c = constraints[static_cast<size_t>(r)];
    vol.rational_basis(c.uvw, row_);
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    for (size_t t = 0; t < row_.index.size(); ++t) {
      const int idx = row_.index[t];
      B_(r, slot_[static_cast<size_t>(idx)]) += row_.value[t];
      s += row_.value[t] * vol.point(idx);
    }
    dS_.row(r) = (c.target - s).transpose();
  }
  if (m == 0) {
    sol_.delta.resize(0, 3);
    sol_.rank = 0;
    sol_.residual_m = 0.0;
    return sol_;
  }
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
  cod.setThreshold(rcond_);
  cod.compute(B_);
  sol_.rank = static_cast<int>(cod.rank());
  sol_.delta = cod.solve(dS_);
  sol_.residual_m = m > 0 ? (B_ * sol_.delta - dS_).rowwise().norm().maxCoeff() : 0.0;
  return sol_;
}

void DirectFfd::apply(NurbsVolume& vol, const FfdSolution& sol) {
  for (size_t t = 0; t < sol.index.size(); ++t) {
    const int idx = sol.index[t];
    vol.set_point(idx, vol.point(idx) + sol.delta.row(static_cast<Eigen::Index>(t)).transpose());
  }
}

const FfdSolution& DirectFfd::deform(NurbsVolume& vol, std::span<const PointConstraint> constraints) {
  solve(vol, constraints);
  apply(vol, sol_);
  return sol_;
}

}  // namespace clay
