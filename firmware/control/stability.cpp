#include "firmware/control/stability.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "firmware/control/filters.hpp"

namespace exo::control {
namespace {

using Mat3 = Eigen::Matrix3d;
using MatX = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxStates, kMaxStates>;

// exp(M) by scaling and squaring with a Taylor series (3x3, no heap); |err| ~ 1e-15 relative.
Mat3 expm3(const Mat3& m) {
  const double norm = m.cwiseAbs().rowwise().sum().maxCoeff();
  int s = 0;
  double scale = 1.0;
  while (norm * scale > 0.25 && s < 60) {
    scale *= 0.5;
    ++s;
  }
  const Mat3 a = m * scale;
  Mat3 term = Mat3::Identity();
  Mat3 sum = Mat3::Identity();
  for (int k = 1; k < 18; ++k) {
    term = term * a / static_cast<double>(k);
    sum += term;
  }
  for (int i = 0; i < s; ++i) sum = sum * sum;
  return sum;
}

// ZOH over a duration h: returns Phi = e^{A h} (2x2) and Gamma = int_0^h e^{A s} ds B (2x1) via the
// augmented matrix [[A, B], [0, 0]].
void zoh(const Eigen::Matrix2d& a, const Eigen::Vector2d& b, double h, Eigen::Matrix2d& phi, Eigen::Vector2d& gam) {
  Mat3 m = Mat3::Zero();
  m.topLeftCorner<2, 2>() = a * h;
  m.topRightCorner<2, 1>() = b * h;
  const Mat3 e = expm3(m);
  phi = e.topLeftCorner<2, 2>();
  gam = e.topRightCorner<2, 1>();
}

bool valid(const FingerModel& f, const LoopModel& l, double k, double b) {
  return f.mass_kg > 0.0 && f.damping_nspm >= 0.0 && f.stiffness_npm >= 0.0 && l.dt_s > 0.0 && l.delay_s >= 0.0 &&
         l.delay_s <= kMaxDelayTicks * l.dt_s && l.filter_hz >= 0.0 && std::isfinite(k) && std::isfinite(b) &&
         std::isfinite(f.mass_kg) && std::isfinite(f.damping_nspm);
}

int build(const FingerModel& f, const LoopModel& l, double k, double bv, MatX& a_cl) {
  const double t = l.dt_s;
  const double dticks = l.delay_s / t;
  int m = static_cast<int>(std::floor(dticks + 1e-12));
  double delta = dticks - m;
  if (delta < 1e-12) delta = 0.0;
  if (m > kMaxDelayTicks) m = kMaxDelayTicks;
  const int n = 5 + m + 1;
  Eigen::Matrix2d a;
  a << 0.0, 1.0, -f.stiffness_npm / f.mass_kg, -f.damping_nspm / f.mass_kg;
  const Eigen::Vector2d bc(0.0, -1.0 / f.mass_kg);
  Eigen::Matrix2d phi_full, phi_late, phi_early;
  Eigen::Vector2d g_late, g_early, g_full;
  zoh(a, bc, t, phi_full, g_full);
  zoh(a, bc, (1.0 - delta) * t, phi_late, g_late);  // the newer force acts last
  zoh(a, bc, delta * t, phi_early, g_early);
  const Eigen::Vector2d g0 = g_late;                // multiplies u[n-m]
  const Eigen::Vector2d g1 = phi_late * g_early;    // multiplies u[n-m-1]

  const LowpassCoeffs c = tustin_lowpass(l.filter_hz, t);
  // Indices: 0 x, 1 v, 2 x_prev, 3 w_prev, 4 y_prev, 5.. u history h_1..h_{m+1} (h_j = u[n-j]).
  // Row vectors of w[n], y[n], u[n] as functions of the state.
  Eigen::Matrix<double, 1, kMaxStates> w = Eigen::Matrix<double, 1, kMaxStates>::Zero();
  w(0) = 1.0 / t;
  w(2) = -1.0 / t;
  Eigen::Matrix<double, 1, kMaxStates> y = Eigen::Matrix<double, 1, kMaxStates>::Zero();
  if (c.bypass) {
    y = w;
  } else {
    y = c.b * w;
    y(3) += c.b;
    y(4) += c.a;
  }
  Eigen::Matrix<double, 1, kMaxStates> u = bv * y;
  u(0) += k;

  a_cl.setZero(n, n);
  // Finger.
  auto add_input = [&](const Eigen::Vector2d& g, const Eigen::Matrix<double, 1, kMaxStates>& row) {
    for (int r = 0; r < 2; ++r)
      for (int j = 0; j < n; ++j) a_cl(r, j) += g(r) * row(j);
  };
  a_cl.block(0, 0, 2, 2) = phi_full;
  Eigen::Matrix<double, 1, kMaxStates> h_row = Eigen::Matrix<double, 1, kMaxStates>::Zero();
  // u[n-m]: the fresh u when m == 0, else the history slot h_m.
  if (m == 0) {
    add_input(g0, u);
  } else {
    h_row.setZero();
    h_row(5 + m - 1) = 1.0;
    add_input(g0, h_row);
  }
  if (delta > 0.0) {
    h_row.setZero();
    h_row(5 + m) = 1.0;  // h_{m+1} = u[n-m-1]
    add_input(g1, h_row);
  }
  // Filter and difference memories.
  a_cl(2, 0) = 1.0;
  for (int j = 0; j < n; ++j) {
    a_cl(3, j) = w(j);
    a_cl(4, j) = y(j);
    a_cl(5, j) = u(j);  // new h_1 = u[n]
  }
  for (int i = 1; i <= m; ++i) a_cl(5 + i, 5 + i - 1) = 1.0;  // shift the history
  return n;
}

}  // namespace

int closed_loop_matrix(const FingerModel& f, const LoopModel& l, double k_npm, double b_nspm, double* out) {
  if (!valid(f, l, k_npm, b_nspm)) return 0;
  MatX a;
  const int n = build(f, l, k_npm, b_nspm, a);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) out[r * n + c] = a(r, c);
  return n;
}

double spectral_radius(const FingerModel& f, const LoopModel& l, double k_npm, double b_nspm) {
  if (!valid(f, l, k_npm, b_nspm)) return -1.0;
  MatX a;
  build(f, l, k_npm, b_nspm, a);
  Eigen::EigenSolver<MatX> es(a, false);
  if (es.info() != Eigen::Success) return -1.0;
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

double eq434_limit(const FingerModel& f, const LoopModel& l, double b_nspm) {
  const double t = l.dt_s;
  const double tau = l.filter_hz > 0.0 ? 1.0 / (2.0 * std::numbers::pi * l.filter_hz) : 0.0;
  const double x = f.damping_nspm * t / (2.0 * f.mass_kg);
  // Bh coth(x) -> 2 Mh / T as Bh -> 0.
  const double rhs = x > 1e-12 ? f.damping_nspm / std::tanh(x) : 2.0 * f.mass_kg / t;
  return (rhs - b_nspm) / (t / 2.0 + tau);
}

double colgate_brown_limit(const FingerModel& f, const LoopModel& l, double b_nspm) {
  return 2.0 * (f.damping_nspm - std::fabs(b_nspm)) / l.dt_s;
}

namespace {
bool stable_wall(const FingerModel& f, const LoopModel& l, double k, double b) {
  const double rho = spectral_radius(f, l, k, b);
  return rho >= 0.0 && rho < 1.0 - 1e-12;
}
}  // namespace

double k_max_near(const FingerModel& f, const LoopModel& l, double b_nspm, double k_guess_npm, double rel_tol) {
  constexpr double kStep = 1.25, kCap = 1e6;
  const auto full = [&] { return stability_limits(f, l, b_nspm, kCap, rel_tol).k_max_npm; };
  if (!(k_guess_npm > 0.0) || !valid(f, l, 1.0, b_nspm)) return full();
  double lo = k_guess_npm, hi = k_guess_npm;
  if (stable_wall(f, l, lo, b_nspm)) {
    for (hi = lo * kStep; stable_wall(f, l, hi, b_nspm); hi *= kStep) {
      lo = hi;
      if (hi > kCap) return full();
    }
  } else {
    for (lo = hi / kStep; !stable_wall(f, l, lo, b_nspm); lo /= kStep) {
      hi = lo;
      if (lo < kCap * 1e-9) return full();
    }
  }
  while (hi - lo > rel_tol * hi) {
    const double mid = 0.5 * (lo + hi);
    (stable_wall(f, l, mid, b_nspm) ? lo : hi) = mid;
  }
  return lo;
}

StabilityResult stability_limits(const FingerModel& f, const LoopModel& l, double b_nspm, double k_cap_npm,
                                 double rel_tol) {
  StabilityResult r{};
  if (!valid(f, l, 1.0, b_nspm) || !(k_cap_npm > 0.0)) return r;
  r.eq434_npm = eq434_limit(f, l, b_nspm);
  r.colgate_brown_npm = colgate_brown_limit(f, l, b_nspm);
  r.ok = true;
  auto stable = [&](double k) { return stable_wall(f, l, k, b_nspm); };
  // The smallest positive stiffness must be stable; else there is no stable wall at this B.
  double lo = k_cap_npm * 1e-9;
  if (!stable(lo)) {
    r.k_max_npm = 0.0;
    return r;
  }
  double hi = lo;
  while (hi < k_cap_npm && stable(hi)) {
    lo = hi;
    hi *= 2.0;
  }
  if (hi >= k_cap_npm) {
    if (stable(k_cap_npm)) {
      r.k_max_npm = k_cap_npm;
      return r;
    }
    hi = k_cap_npm;
  }
  while (hi - lo > rel_tol * hi) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? lo : hi) = mid;
  }
  r.k_max_npm = lo;
  return r;
}

}  // namespace exo::control
