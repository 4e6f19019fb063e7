#include "host_tools/clay/contact.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace clay {

namespace {

const Eigen::Vector3d& partial(const NurbsVolume::Jet& j, int dir) { return dir == 0 ? j.Su : dir == 1 ? j.Sv : j.Sw; }

}  // namespace

SurfaceContact::SurfaceContact(const NurbsVolume& vol, FaceSpec face, int nodes_per_dir)
    : face_(face), nodes_(nodes_per_dir) {
  if (face_.face_dir < 0 || face_.face_dir > 2) throw std::invalid_argument("contact: face direction outside 0..2");
  if (nodes_ < 2) throw std::invalid_argument("contact: need at least 2 nodes per direction");
  int k = 0;
  for (int d = 0; d < 3; ++d)
    if (d != face_.face_dir) dirs_[static_cast<size_t>(k++)] = d;
  a_.resize(static_cast<size_t>(nodes_));
  b_.resize(static_cast<size_t>(nodes_));
  for (int i = 0; i < nodes_; ++i) {
    const double t = static_cast<double>(i) / (nodes_ - 1);
    a_[static_cast<size_t>(i)] = vol.lo(dirs_[0]) + t * (vol.hi(dirs_[0]) - vol.lo(dirs_[0]));
    b_[static_cast<size_t>(i)] = vol.lo(dirs_[1]) + t * (vol.hi(dirs_[1]) - vol.lo(dirs_[1]));
  }
  lat_.resize(static_cast<size_t>(nodes_ * nodes_));
  refresh(vol);
}

Eigen::Vector3d SurfaceContact::uvw_of(const NurbsVolume& vol, double a, double b) const {
  Eigen::Vector3d uvw;
  uvw[face_.face_dir] = face_.at_max ? vol.hi(face_.face_dir) : vol.lo(face_.face_dir);
  uvw[dirs_[0]] = a;
  uvw[dirs_[1]] = b;
  return uvw;
}

void SurfaceContact::refresh(const NurbsVolume& vol) {
  for (int i = 0; i < nodes_; ++i)
    for (int j = 0; j < nodes_; ++j) {
      const Eigen::Vector3d s = vol.evaluate(uvw_of(vol, a_[static_cast<size_t>(i)], b_[static_cast<size_t>(j)]));
      lat_[static_cast<size_t>(i * nodes_ + j)] = {s[face_.lateral_axes[0]], s[face_.lateral_axes[1]]};
    }
}

bool SurfaceContact::nodal_estimate(double x, double y, Eigen::Vector2d& ab) const {
  const Eigen::Vector2d f(x, y);
  const auto node = [this](int i, int j) -> const Eigen::Vector2d& { return lat_[static_cast<size_t>(i * nodes_ + j)]; };
  const auto par = [this](int i, int j) { return Eigen::Vector2d(a_[static_cast<size_t>(i)], b_[static_cast<size_t>(j)]); };
  constexpr double kEdge = 1e-9;  // barycentric slack so points on shared edges are not lost
  for (int i = 0; i + 1 < nodes_; ++i)
    for (int j = 0; j + 1 < nodes_; ++j) {
      const Eigen::Vector2d& p00 = node(i, j);
      const Eigen::Vector2d& p10 = node(i + 1, j);
      const Eigen::Vector2d& p11 = node(i + 1, j + 1);
      const Eigen::Vector2d& p01 = node(i, j + 1);
      const Eigen::Vector2d lo = p00.cwiseMin(p10).cwiseMin(p11).cwiseMin(p01);
      const Eigen::Vector2d hi = p00.cwiseMax(p10).cwiseMax(p11).cwiseMax(p01);
      if ((f.array() < lo.array() - kEdge).any() || (f.array() > hi.array() + kEdge).any()) continue;
      // Two triangles per cell; linear interpolation of the known parameters inside the one that
      // holds the point.
      const std::array<std::array<int, 2>, 3> tris[2] = {{{{i, j}, {i + 1, j}, {i + 1, j + 1}}},
                                                         {{{i, j}, {i + 1, j + 1}, {i, j + 1}}}};
      for (const auto& t : tris) {
        const Eigen::Vector2d& A = node(t[0][0], t[0][1]);
        const Eigen::Vector2d& Bn = node(t[1][0], t[1][1]);
        const Eigen::Vector2d& C = node(t[2][0], t[2][1]);
        Eigen::Matrix2d M;
        M.col(0) = Bn - A;
        M.col(1) = C - A;
        const double det = M.determinant();
        if (std::abs(det) < 1e-300) continue;  // a degenerate (folded) triangle carries no estimate
        const Eigen::Vector2d l = M.inverse() * (f - A);
        if (l[0] < -kEdge || l[1] < -kEdge || l[0] + l[1] > 1.0 + kEdge) continue;
        ab = par(t[0][0], t[0][1]) + l[0] * (par(t[1][0], t[1][1]) - par(t[0][0], t[0][1])) +
             l[1] * (par(t[2][0], t[2][1]) - par(t[0][0], t[0][1]));
        return true;
      }
    }
  return false;
}

ContactResult SurfaceContact::find(const NurbsVolume& vol, double lat0_m, double lat1_m, int max_newton,
                                   double tol_m) const {
  ContactResult res;
  Eigen::Vector2d ab;
  if (!nodal_estimate(lat0_m, lat1_m, ab)) return res;
  res.initial_ab = ab;
  const int l0 = face_.lateral_axes[0], l1 = face_.lateral_axes[1];
  const Eigen::Vector2d target(lat0_m, lat1_m);
  NurbsVolume::Jet j = vol.jet(uvw_of(vol, ab[0], ab[1]));
  Eigen::Vector2d F(j.S[l0] - target[0], j.S[l1] - target[1]);
  while (res.newton_iters < max_newton && F.norm() > tol_m) {
    const Eigen::Vector3d& Sa = partial(j, dirs_[0]);
    const Eigen::Vector3d& Sb = partial(j, dirs_[1]);
    Eigen::Matrix2d J;
    J << Sa[l0], Sb[l0], Sa[l1], Sb[l1];
    const Eigen::Vector2d step = J.fullPivLu().solve(F);
    if (!step.allFinite()) break;
    ab -= step;
    ab[0] = std::clamp(ab[0], vol.lo(dirs_[0]), vol.hi(dirs_[0]));
    ab[1] = std::clamp(ab[1], vol.lo(dirs_[1]), vol.hi(dirs_[1]));
    j = vol.jet(uvw_of(vol, ab[0], ab[1]));
    F = {j.S[l0] - target[0], j.S[l1] - target[1]};
    ++res.newton_iters;
  }
  res.uvw = uvw_of(vol, ab[0], ab[1]);
  res.point = j.S;
  res.lateral_error_m = F.norm();
  Eigen::Vector3d n = partial(j, dirs_[0]).cross(partial(j, dirs_[1]));
  const Eigen::Vector3d out = (face_.at_max ? 1.0 : -1.0) * partial(j, face_.face_dir);
  if (n.dot(out) < 0.0) n = -n;
  const double len = n.norm();
  if (len > 0.0) res.normal = n / len;
  // 1 um: far below what a finger feels, far above the Newton tolerance.
  res.found = res.lateral_error_m < 1e-6;
  return res;
}

}  // namespace clay
