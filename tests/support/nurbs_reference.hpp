// An independent NURBS volume reference for the clay tests: the Cox-de Boor recursion evaluated
// for every basis function and eq. 5.4 summed over every control point (no span search, no
// triangular tables, nothing shared with host_tools/clay).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <vector>

namespace clay_ref {

// N_{i,p}(u) by the recursive definition (0/0 = 0); the right end of the domain is taken as
// belonging to the last non-empty span.
inline double cox_de_boor(int i, int p, double u, const std::vector<double>& U) {
  const auto at = [&U](int k) { return U[static_cast<size_t>(k)]; };
  if (p == 0) {
    const double last = U.back();
    if (u == last) {
      // The last non-empty span [U[k], U[k+1]) with U[k+1] == last owns u == last.
      return (at(i) < at(i + 1) && at(i + 1) == last) ? 1.0 : 0.0;
    }
    return (at(i) <= u && u < at(i + 1)) ? 1.0 : 0.0;
  }
  double a = 0.0, b = 0.0;
  const double d1 = at(i + p) - at(i), d2 = at(i + p + 1) - at(i + 1);
  if (d1 > 0) a = (u - at(i)) / d1 * cox_de_boor(i, p - 1, u, U);
  if (d2 > 0) b = (at(i + p + 1) - u) / d2 * cox_de_boor(i + 1, p - 1, u, U);
  return a + b;
}

struct Volume {
  int p[3];
  std::vector<double> U[3];
  int n[3];
  std::vector<Eigen::Vector3d> P;  // (i * n1 + j) * n2 + k
  std::vector<double> W;
};

inline Volume make_volume(const std::array<int, 3>& deg, const std::array<std::vector<double>, 3>& U,
                          const std::vector<Eigen::Vector3d>& P, const std::vector<double>& W) {
  Volume r;
  for (size_t d = 0; d < 3; ++d) {
    r.p[d] = deg[d];
    r.U[d] = U[d];
    r.n[d] = static_cast<int>(U[d].size()) - deg[d] - 1;
  }
  r.P = P;
  r.W = W;
  return r;
}

// All rational basis values R_ijk(u, v, w), one per control point (zeros included).
inline std::vector<double> rational_row(const Volume& v, const Eigen::Vector3d& uvw) {
  std::vector<double> Nu(static_cast<size_t>(v.n[0])), Nv(static_cast<size_t>(v.n[1])), Nw(static_cast<size_t>(v.n[2]));
  for (int i = 0; i < v.n[0]; ++i) Nu[static_cast<size_t>(i)] = cox_de_boor(i, v.p[0], uvw[0], v.U[0]);
  for (int j = 0; j < v.n[1]; ++j) Nv[static_cast<size_t>(j)] = cox_de_boor(j, v.p[1], uvw[1], v.U[1]);
  for (int k = 0; k < v.n[2]; ++k) Nw[static_cast<size_t>(k)] = cox_de_boor(k, v.p[2], uvw[2], v.U[2]);
  std::vector<double> R(v.P.size());
  double den = 0.0;
  for (int i = 0; i < v.n[0]; ++i)
    for (int j = 0; j < v.n[1]; ++j)
      for (int k = 0; k < v.n[2]; ++k) {
        const size_t idx = static_cast<size_t>((i * v.n[1] + j) * v.n[2] + k);
        R[idx] = Nu[static_cast<size_t>(i)] * Nv[static_cast<size_t>(j)] * Nw[static_cast<size_t>(k)] * v.W[idx];
        den += R[idx];
      }
  for (double& r : R) r /= den;
  return R;
}

// Eq. 5.4 / 5.5 summed over every control point.
inline Eigen::Vector3d evaluate(const Volume& v, const Eigen::Vector3d& uvw) {
  const std::vector<double> R = rational_row(v, uvw);
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (size_t t = 0; t < R.size(); ++t) s += R[t] * v.P[t];
  return s;
}

}  // namespace clay_ref
