// sin and cos of an angle given in turns (2 pi x), without the library call: the plant's two
// periodic uses take their angle in turns (the Box-Muller normal's 2 pi u, the intent's sine
// 2 pi f (t - t0)), so the reduction to the nearest quarter turn is exact and what is left is
// one polynomial on [-pi/4, pi/4]. Within 4e-16 of std::sin/std::cos (test_sim_plant's
// SimTurns), about a quarter of glibc's sincos in instructions.
#pragma once
#include <cmath>
#include <cstdint>

namespace exo::sim {

namespace turns_detail {
constexpr double kHalfPi = 1.5707963267948966;
// Taylor coefficients of sin(pi/2 f) / f and cos(pi/2 f) in f^2: (pi/2)^n / n! with the signs.
// On |f| <= 1/2 (|angle| <= pi/4) the first neglected terms are below 1e-17.
constexpr double coef(int n) {
  double c = 1.0;
  for (int i = 1; i <= n; ++i) c *= kHalfPi / i;
  return (n / 2) % 2 ? -c : c;
}
}  // namespace turns_detail

// s = sin(2 pi x), c = cos(2 pi x).
inline void sincos_turns(double x, double& s, double& c) {
  using namespace turns_detail;
  const double x4 = 4.0 * x;  // quarter turns (exact)
  if (!(std::fabs(x4) < 0x1p50)) {  // beyond that a turn has no fraction left (and NaN, inf)
    s = std::sin(6.283185307179586 * x);
    c = std::cos(6.283185307179586 * x);
    return;
  }
  // The nearest whole quarter turn (the 1.5 * 2^52 shift rounds to nearest in double) and the
  // rest, f in [-1/2, 1/2] quarter turns: both exact.
  const double q = (x4 + 0x1.8p52) - 0x1.8p52;
  const double f = x4 - q;
  const double z = f * f;
  const double sf =
      f * (coef(1) + z * (coef(3) + z * (coef(5) + z * (coef(7) + z * (coef(9) + z * (coef(11) + z * (coef(13) + z * coef(15))))))));
  const double cf =
      coef(0) + z * (coef(2) + z * (coef(4) + z * (coef(6) + z * (coef(8) + z * (coef(10) + z * (coef(12) + z * (coef(14) + z * coef(16))))))));
  switch (static_cast<std::int64_t>(q) & 3) {
    case 0: s = sf, c = cf; break;
    case 1: s = cf, c = -sf; break;
    case 2: s = -sf, c = -cf; break;
    default: s = -cf, c = sf; break;
  }
}

inline double sin_turns(double x) {
  double s, c;
  sincos_turns(x, s, c);
  return s;
}

}  // namespace exo::sim
