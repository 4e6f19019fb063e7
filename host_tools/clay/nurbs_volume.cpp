#include "host_tools/clay/nurbs_volume.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace clay {

namespace {

double binomial(int n, int k) {
  double b = 1.0;
  for (int i = 1; i <= k; ++i) b = b * (n - k + i) / i;
  return b;
}

void validate_knots(int dir, int p, int n_ctrl, const Knots& U) {
  const std::string where = "NURBS volume direction " + std::to_string(dir) + ": ";
  if (p < 1 || p > kMaxDegree)
    throw std::invalid_argument(where + "degree " + std::to_string(p) + " outside 1.." + std::to_string(kMaxDegree));
  if (n_ctrl < p + 1) throw std::invalid_argument(where + "needs at least degree + 1 control points");
  if (U.size() != static_cast<size_t>(n_ctrl + p + 1))
    throw std::invalid_argument(where + "knot vector needs n_ctrl + degree + 1 = " + std::to_string(n_ctrl + p + 1) +
                                " knots, has " + std::to_string(U.size()));
  for (size_t i = 0; i < U.size(); ++i) {
    if (!std::isfinite(U[i])) throw std::invalid_argument(where + "knot not finite");
    if (i > 0 && U[i] < U[i - 1]) throw std::invalid_argument(where + "knots decrease");
  }
  const size_t ps = static_cast<size_t>(p);
  for (size_t i = 1; i <= ps; ++i) {
    if (U[i] != U[0] || U[U.size() - 1 - i] != U.back())
      throw std::invalid_argument(where + "knot vector must be clamped (end knots of multiplicity degree + 1)");
  }
  if (!(U[ps + 1] > U[0]) || !(U[U.size() - ps - 2] < U.back()))
    throw std::invalid_argument(where + "end knots must have multiplicity exactly degree + 1");
  // Interior multiplicity above p would make the volume discontinuous (and the span search ambiguous).
  for (size_t i = ps + 1; i + ps + 1 < U.size(); ++i) {
    size_t mult = 1;
    while (i + mult < U.size() - ps - 1 && U[i + mult] == U[i]) ++mult;
    if (mult > ps) throw std::invalid_argument(where + "interior knot multiplicity above the degree");
  }
}

}  // namespace

int find_span(int n, int p, double u, const Knots& U) {
  const auto at = [&U](int i) { return U[static_cast<size_t>(i)]; };
  if (u >= at(n + 1)) return n;  // the end of the domain belongs to the last non-empty span
  if (u <= at(p)) return p;
  int low = p, high = n + 1, mid = (low + high) / 2;
  while (u < at(mid) || u >= at(mid + 1)) {
    if (u < at(mid))
      high = mid;
    else
      low = mid;
    mid = (low + high) / 2;
  }
  return mid;
}

void basis_funs(int span, double u, int p, const Knots& U, double* N) {
  std::array<double, kMaxDegree + 1> left{}, right{};
  const auto at = [&U](int i) { return U[static_cast<size_t>(i)]; };
  N[0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[static_cast<size_t>(j)] = u - at(span + 1 - j);
    right[static_cast<size_t>(j)] = at(span + j) - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      const double temp = N[r] / (right[static_cast<size_t>(r + 1)] + left[static_cast<size_t>(j - r)]);
      N[r] = saved + right[static_cast<size_t>(r + 1)] * temp;
      saved = left[static_cast<size_t>(j - r)] * temp;
    }
    N[j] = saved;
  }
}

void ders_basis_funs(int span, double u, int p, int n_ders, const Knots& U, double* ders) {
  constexpr int M = kMaxDegree + 1;
  double ndu[M][M];
  double a[2][M];
  std::array<double, M> left{}, right{};
  const auto at = [&U](int i) { return U[static_cast<size_t>(i)]; };
  const int stride = p + 1;
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[static_cast<size_t>(j)] = u - at(span + 1 - j);
    right[static_cast<size_t>(j)] = at(span + j) - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[static_cast<size_t>(r + 1)] + left[static_cast<size_t>(j - r)];  // lower triangle: knot differences
      const double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[static_cast<size_t>(r + 1)] * temp;  // upper triangle: basis functions
      saved = left[static_cast<size_t>(j - r)] * temp;
    }
    ndu[j][j] = saved;
  }
  for (int j = 0; j <= p; ++j) ders[j] = ndu[j][p];
  const int n = std::min(n_ders, p);
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= n; ++k) {
      double d = 0.0;
      const int rk = r - k, pk = p - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        d += a[s2][k] * ndu[r][pk];
      }
      ders[k * stride + r] = d;
      std::swap(s1, s2);
    }
  }
  double factor = p;
  for (int k = 1; k <= n; ++k) {
    for (int j = 0; j <= p; ++j) ders[k * stride + j] *= factor;
    factor *= (p - k);
  }
  for (int k = n + 1; k <= n_ders; ++k)
    for (int j = 0; j <= p; ++j) ders[k * stride + j] = 0.0;  // a degree-p polynomial has no higher derivatives
}

Knots clamped_uniform_knots(int n_ctrl, int degree, double lo, double hi) {
  if (degree < 1 || n_ctrl < degree + 1) throw std::invalid_argument("clamped_uniform_knots: need n_ctrl > degree >= 1");
  Knots U(static_cast<size_t>(n_ctrl + degree + 1));
  const int n_spans = n_ctrl - degree;
  for (size_t i = 0; i < U.size(); ++i) {
    const int k = static_cast<int>(i) - degree;
    if (k <= 0)
      U[i] = lo;
    else if (k >= n_spans)
      U[i] = hi;
    else
      U[i] = lo + (hi - lo) * k / n_spans;
  }
  return U;
}

std::vector<double> greville(const Knots& U, int degree) {
  const size_t n_ctrl = U.size() - static_cast<size_t>(degree) - 1;
  std::vector<double> xi(n_ctrl);
  for (size_t i = 0; i < n_ctrl; ++i) {
    double s = 0.0;
    for (size_t j = 1; j <= static_cast<size_t>(degree); ++j) s += U[i + j];
    xi[i] = s / degree;
  }
  return xi;
}

NurbsVolume::NurbsVolume(std::array<int, 3> degree, std::array<Knots, 3> knots, std::vector<Eigen::Vector3d> points,
                         std::vector<double> weights)
    : degree_(degree), knots_(std::move(knots)), points_(std::move(points)), weights_(std::move(weights)) {
  size_t total = 1;
  for (size_t d = 0; d < 3; ++d) {
    n_[d] = static_cast<int>(knots_[d].size()) - degree_[d] - 1;
    validate_knots(static_cast<int>(d), degree_[d], n_[d], knots_[d]);
    total *= static_cast<size_t>(n_[d]);
  }
  if (points_.size() != total || weights_.size() != total)
    throw std::invalid_argument("NURBS volume: need " + std::to_string(total) + " control points and weights, have " +
                                std::to_string(points_.size()) + " and " + std::to_string(weights_.size()));
  for (size_t i = 0; i < total; ++i) {
    if (!points_[i].allFinite()) throw std::invalid_argument("NURBS volume: control point not finite");
    if (!(weights_[i] > 0.0) || !std::isfinite(weights_[i]))
      throw std::invalid_argument("NURBS volume: weights must be positive and finite");
  }
}

double NurbsVolume::lo(int dir) const { return knots(dir)[static_cast<size_t>(degree(dir))]; }
double NurbsVolume::hi(int dir) const { return knots(dir)[static_cast<size_t>(n_ctrl(dir))]; }

Eigen::Vector3d NurbsVolume::clamp(const Eigen::Vector3d& uvw) const {
  Eigen::Vector3d c;
  for (int d = 0; d < 3; ++d) c[d] = std::clamp(uvw[d], lo(d), hi(d));
  return c;
}

void NurbsVolume::spans(const Eigen::Vector3d& uvw_in, int order, Spans& s) const {
  const Eigen::Vector3d uvw = clamp(uvw_in);
  for (size_t d = 0; d < 3; ++d) {
    const int p = degree_[d];
    s.span[d] = find_span(n_[d] - 1, p, uvw[static_cast<Eigen::Index>(d)], knots_[d]);
    if (order == 0)
      basis_funs(s.span[d], uvw[static_cast<Eigen::Index>(d)], p, knots_[d], s.ders[d].data());
    else
      ders_basis_funs(s.span[d], uvw[static_cast<Eigen::Index>(d)], p, order, knots_[d], s.ders[d].data());
  }
}

Eigen::Vector3d NurbsVolume::evaluate(const Eigen::Vector3d& uvw) const {
  Spans s;
  spans(uvw, 0, s);
  const int p = degree_[0], q = degree_[1], r = degree_[2];
  Eigen::Vector3d num = Eigen::Vector3d::Zero();
  double den = 0.0;
  for (int i = 0; i <= p; ++i) {
    const double nu = s.ders[0][static_cast<size_t>(i)];
    for (int j = 0; j <= q; ++j) {
      const double nuv = nu * s.ders[1][static_cast<size_t>(j)];
      const int base = index(s.span[0] - p + i, s.span[1] - q + j, s.span[2] - r);
      for (int k = 0; k <= r; ++k) {
        const double b = nuv * s.ders[2][static_cast<size_t>(k)] * weights_[static_cast<size_t>(base + k)];
        num += b * points_[static_cast<size_t>(base + k)];
        den += b;
      }
    }
  }
  return num / den;
}

void NurbsVolume::derivatives(const Eigen::Vector3d& uvw, int order, Derivatives& out) const {
  if (order < 0 || order > kMaxDerivOrder)
    throw std::invalid_argument("NURBS volume: derivative order outside 0.." + std::to_string(kMaxDerivOrder));
  Spans s;
  spans(uvw, order, s);
  const int p = degree_[0], q = degree_[1], r = degree_[2];
  const int su = p + 1, sv = q + 1, sw = r + 1;
  // Homogeneous derivatives: A = sum N W P (numerator), w = sum N W (denominator).
  constexpr int O = kMaxDerivOrder + 1;
  Eigen::Vector3d A[O][O][O];
  double w[O][O][O];
  for (int a = 0; a <= order; ++a)
    for (int b = 0; a + b <= order; ++b)
      for (int c = 0; a + b + c <= order; ++c) {
        A[a][b][c].setZero();
        w[a][b][c] = 0.0;
      }
  for (int i = 0; i <= p; ++i)
    for (int j = 0; j <= q; ++j) {
      const int base = index(s.span[0] - p + i, s.span[1] - q + j, s.span[2] - r);
      for (int k = 0; k <= r; ++k) {
        const double wt = weights_[static_cast<size_t>(base + k)];
        const Eigen::Vector3d wp = wt * points_[static_cast<size_t>(base + k)];
        for (int a = 0; a <= order; ++a) {
          const double na = s.ders[0][static_cast<size_t>(a * su + i)];
          if (na == 0.0) continue;
          for (int b = 0; a + b <= order; ++b) {
            const double nab = na * s.ders[1][static_cast<size_t>(b * sv + j)];
            if (nab == 0.0) continue;
            for (int c = 0; a + b + c <= order; ++c) {
              const double n = nab * s.ders[2][static_cast<size_t>(c * sw + k)];
              A[a][b][c] += n * wp;
              w[a][b][c] += n * wt;
            }
          }
        }
      }
    }
  // Quotient rule (Piegl & Tiller eq. 4.20 in three parameters), lowest orders first.
  out.order = order;
  for (int k = 0; k <= order; ++k)
    for (int l = 0; k + l <= order; ++l)
      for (int m = 0; k + l + m <= order; ++m) {
        Eigen::Vector3d v = A[k][l][m];
        for (int i = 0; i <= k; ++i)
          for (int j = 0; j <= l; ++j)
            for (int h = 0; h <= m; ++h) {
              if (i == 0 && j == 0 && h == 0) continue;
              v -= binomial(k, i) * binomial(l, j) * binomial(m, h) * w[i][j][h] * out.at(k - i, l - j, m - h);
            }
        out.at(k, l, m) = v / w[0][0][0];
      }
}

NurbsVolume::Jet NurbsVolume::jet(const Eigen::Vector3d& uvw) const {
  Derivatives d;
  derivatives(uvw, 1, d);
  return {d.at(0, 0, 0), d.at(1, 0, 0), d.at(0, 1, 0), d.at(0, 0, 1)};
}

void NurbsVolume::rational_basis(const Eigen::Vector3d& uvw, BasisRow& row) const {
  Spans s;
  spans(uvw, 0, s);
  const int p = degree_[0], q = degree_[1], r = degree_[2];
  const size_t n = static_cast<size_t>((p + 1) * (q + 1) * (r + 1));
  row.index.resize(n);
  row.value.resize(n);
  size_t t = 0;
  double den = 0.0;
  for (int i = 0; i <= p; ++i)
    for (int j = 0; j <= q; ++j) {
      const int base = index(s.span[0] - p + i, s.span[1] - q + j, s.span[2] - r);
      for (int k = 0; k <= r; ++k, ++t) {
        const double b = s.ders[0][static_cast<size_t>(i)] * s.ders[1][static_cast<size_t>(j)] *
                         s.ders[2][static_cast<size_t>(k)] * weights_[static_cast<size_t>(base + k)];
        row.index[t] = base + k;
        row.value[t] = b;
        den += b;
      }
    }
  for (double& v : row.value) v /= den;
}

NurbsVolume make_box_volume(std::array<int, 3> degree, std::array<int, 3> n_ctrl, const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& size) {
  std::array<Knots, 3> knots;
  std::array<std::vector<double>, 3> xi;
  for (size_t d = 0; d < 3; ++d) {
    knots[d] = clamped_uniform_knots(n_ctrl[d], degree[d]);
    xi[d] = greville(knots[d], degree[d]);
  }
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(static_cast<size_t>(n_ctrl[0] * n_ctrl[1] * n_ctrl[2]));
  for (const double a : xi[0])
    for (const double b : xi[1])
      for (const double c : xi[2]) pts.push_back(origin + Eigen::Vector3d(a, b, c).cwiseProduct(size));
  std::vector<double> w(pts.size(), 1.0);
  return NurbsVolume(degree, std::move(knots), std::move(pts), std::move(w));
}

}  // namespace clay
