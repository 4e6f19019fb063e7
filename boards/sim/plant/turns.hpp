// sin of an angle given in turns (2 pi x), without the library call: the intent's sine takes its
// angle in turns (2 pi f (t - t0)), so the reduction to the nearest quarter turn is exact and
// what is left is one polynomial on [-pi/4, pi/4]. Within 3e-16 of the long-double library's sin
// (test_sim_plant's SimTurns), about 40 % of glibc's sin in instructions (callgrind).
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
inline constexpr double kCoef[17] = {coef(0),  coef(1),  coef(2),  coef(3),  coef(4),  coef(5),
                                     coef(6),  coef(7),  coef(8),  coef(9),  coef(10), coef(11),
                                     coef(12), coef(13), coef(14), coef(15), coef(16)};
// sin(pi/2 f) and cos(pi/2 f) on |f| <= 1/2, by Horner.
inline double sin_quarter(double f, double z) {
  return f * (kCoef[1] + z * (kCoef[3] + z * (kCoef[5] + z * (kCoef[7] + z * (kCoef[9] + z * (kCoef[11] + z * (kCoef[13] + z * kCoef[15])))))));
}
inline double cos_quarter(double z) {
  return kCoef[0] + z * (kCoef[2] + z * (kCoef[4] + z * (kCoef[6] + z * (kCoef[8] + z * (kCoef[10] + z * (kCoef[12] + z * (kCoef[14] + z * kCoef[16])))))));
}
// The nearest whole quarter turn q to 4 x (the 1.5 * 2^52 shift rounds to nearest in double) and
// the rest, f = 4 x - q in [-1/2, 1/2] quarter turns: both exact. False beyond 2^50 quarter turns
// (no fraction of a turn is left there), for NaN and inf.
inline bool quarters(double x, double& q, double& f) {
  const double x4 = 4.0 * x;  // exact
  if (!(std::fabs(x4) < 0x1p50)) return false;
  q = (x4 + 0x1.8p52) - 0x1.8p52;
  f = x4 - q;
  return true;
}
}  // namespace turns_detail

// sin(2 pi x): of the quadrant's sin or cos polynomial, the one the quadrant takes.
inline double sin_turns(double x) {
  using namespace turns_detail;
  double q, f;
  if (!quarters(x, q, f)) return std::sin(6.283185307179586 * x);
  const std::int64_t k = static_cast<std::int64_t>(q) & 3;
  const double r = (k & 1) ? cos_quarter(f * f) : sin_quarter(f, f * f);
  return (k & 2) ? -r : r;
}

}  // namespace exo::sim
