// Trivariate NURBS volumes (dissertation section 5.3.1, eq. 5.4-5.8), evaluated with Piegl &
// Tiller's algorithms (The NURBS Book, 2nd ed.: A2.1 FindSpan, A2.2 BasisFuns, A2.3 DersBasisFuns,
// and the rational derivative recursion of eq. 4.20 extended to three parameters). Only the
// (p+1)(q+1)(r+1) non-zero basis terms are touched; evaluation does not allocate.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <vector>

namespace clay {

// Largest supported degree per direction and derivative order: fixed stack buffers keep evaluation
// free of allocation (the stream step runs at up to 100 Hz with hundreds of evaluations).
inline constexpr int kMaxDegree = 7;
inline constexpr int kMaxDerivOrder = 3;

using Knots = std::vector<double>;

// A2.1: the knot span index s with U[s] <= u < U[s+1] (u = U[n+1] maps to the last span).
// n is the index of the last control point (count - 1), p the degree.
int find_span(int n, int p, double u, const Knots& U);

// A2.2: the p+1 non-zero basis functions N[s-p..s] at u into N[0..p].
void basis_funs(int span, double u, int p, const Knots& U, double* N);

// A2.3: the non-zero basis functions and their derivatives up to order n_ders (<= p is meaningful,
// higher orders are zero): ders[k * (p + 1) + j] = d^k N_{span-p+j,p} / du^k.
void ders_basis_funs(int span, double u, int p, int n_ders, const Knots& U, double* ders);

// A clamped (open) knot vector with uniformly spaced interior knots on [lo, hi].
Knots clamped_uniform_knots(int n_ctrl, int degree, double lo = 0.0, double hi = 1.0);

// Greville abscissae xi_i = (U[i+1] + ... + U[i+p]) / p: placing control points at them gives a
// B-spline that reproduces the identity (linear precision), for any knot vector.
std::vector<double> greville(const Knots& U, int degree);

class NurbsVolume {
 public:
  // Control points and weights in the order of eq. 5.8: index (i * nv + j) * nw + k, k fastest.
  // Throws std::invalid_argument on inconsistent sizes, unsupported degrees, non-clamped or
  // decreasing knots, or non-positive weights.
  NurbsVolume(std::array<int, 3> degree, std::array<Knots, 3> knots, std::vector<Eigen::Vector3d> points,
              std::vector<double> weights);

  int degree(int dir) const { return degree_[static_cast<size_t>(dir)]; }
  int n_ctrl(int dir) const { return n_[static_cast<size_t>(dir)]; }
  const Knots& knots(int dir) const { return knots_[static_cast<size_t>(dir)]; }
  int n_points() const { return static_cast<int>(points_.size()); }
  int index(int i, int j, int k) const { return (i * n_[1] + j) * n_[2] + k; }
  const Eigen::Vector3d& point(int idx) const { return points_[static_cast<size_t>(idx)]; }
  double weight(int idx) const { return weights_[static_cast<size_t>(idx)]; }
  void set_point(int idx, const Eigen::Vector3d& p) { points_[static_cast<size_t>(idx)] = p; }
  const std::vector<Eigen::Vector3d>& points() const { return points_; }
  // The parameter interval [U[p], U[n+1]] of direction dir.
  double lo(int dir) const;
  double hi(int dir) const;
  // Parameter clamped into the domain (evaluation clamps; Newton steps may leave the domain).
  Eigen::Vector3d clamp(const Eigen::Vector3d& uvw) const;

  // S(u, v, w), eq. 5.4.
  Eigen::Vector3d evaluate(const Eigen::Vector3d& uvw) const;

  // Partial derivatives up to total order `order` (<= kMaxDerivOrder):
  // at(a, b, c) = d^(a+b+c) S / du^a dv^b dw^c; at(0, 0, 0) is S itself.
  struct Derivatives {
    int order = 0;
    std::array<Eigen::Vector3d, (kMaxDerivOrder + 1) * (kMaxDerivOrder + 1) * (kMaxDerivOrder + 1)> d{};
    const Eigen::Vector3d& at(int a, int b, int c) const { return d[slot(a, b, c)]; }
    Eigen::Vector3d& at(int a, int b, int c) { return d[slot(a, b, c)]; }
    static size_t slot(int a, int b, int c) {
      return static_cast<size_t>((a * (kMaxDerivOrder + 1) + b) * (kMaxDerivOrder + 1) + c);
    }
  };
  void derivatives(const Eigen::Vector3d& uvw, int order, Derivatives& out) const;

  // The point and its three first partials (the Newton steps of the contact search use these).
  struct Jet {
    Eigen::Vector3d S, Su, Sv, Sw;
  };
  Jet jet(const Eigen::Vector3d& uvw) const;

  // The non-zero rational basis functions R_ijk = N_ijk W_ijk / (N W^T) at uvw (the row of B in
  // eq. 5.9): S = sum value[t] * P[index[t]]. Sizes (p+1)(q+1)(r+1); buffers reused by the caller.
  struct BasisRow {
    std::vector<int> index;
    std::vector<double> value;
  };
  void rational_basis(const Eigen::Vector3d& uvw, BasisRow& row) const;

 private:
  struct Spans {
    std::array<int, 3> span;
    std::array<std::array<double, (kMaxDerivOrder + 1) * (kMaxDegree + 1)>, 3> ders;
  };
  void spans(const Eigen::Vector3d& uvw, int order, Spans& s) const;

  std::array<int, 3> degree_;
  std::array<Knots, 3> knots_;
  std::array<int, 3> n_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<double> weights_;
};

// A box volume: control points at the Greville abscissae of clamped uniform knots, mapped
// affinely onto [origin, origin + size] (u -> x, v -> y, w -> z of the lattice, i.e. axes 0, 1, 2),
// all weights 1. The volume is then exactly the affine map of its parameters.
NurbsVolume make_box_volume(std::array<int, 3> degree, std::array<int, 3> n_ctrl, const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& size);

}  // namespace clay
