// sin and cos of an angle in radians, together and without the library call: the arm's six joint
// angles and the exoskeleton's two arc angles on every arm step (angles in turns: turns.hpp). The
// nearest quarter turn k by rounding x 2/pi, the rest r = x - k pi/2 with pi/2 in three parts (the
// first two short enough that k times them is exact) as r + r_lo, then the Taylor series of sin r
// and cos r on [-pi/4, pi/4] to degree 17 and 18 (the first neglected terms below 1e-19) with
// r_lo's first-order terms. Within 0.8 ulp of the exact value over +-20 rad (glibc's: 0.52;
// test_sim_plant's SimSinCos), in about half of glibc's sin and cos instructions. |x| >= 2^20
// (and NaN, inf) goes to the library.
#pragma once
#include <bit>
#include <cmath>
#include <cstdint>

namespace exo::sim {

struct SinCos {
  double sin, cos;
};

// sin and cos of k quarter turns plus the angle whose sin and cos are s and c.
[[gnu::always_inline]] inline SinCos by_quadrant(std::int64_t k, double s, double c) {
  switch (k & 3) {
    case 0: return {s, c};
    case 1: return {c, -s};
    case 2: return {-s, -c};
    default: return {-c, s};
  }
}

[[gnu::always_inline]] inline SinCos sin_cos(double x) {
  if (x == 0.0) return {x, 1.0};  // sin(-0) = -0
  if (!(std::fabs(x) < 0x1p20)) return {std::sin(x), std::cos(x)};
  constexpr double kHalfPi = 1.57079632679489661923;  // the double nearest pi/2
  // pi/2 = kHi + kMid + kLo: kHi the double nearest pi/2 with its last 21 mantissa bits cleared,
  // kMid the rest of that double (at most 21 significant bits), kLo pi/2 minus that double.
  constexpr double kHi = std::bit_cast<double>(std::bit_cast<std::uint64_t>(kHalfPi) & ~((std::uint64_t{1} << 21) - 1));
  constexpr double kMid = kHalfPi - kHi;
  constexpr double kLo = 6.123233995736766036e-17;
  // Round to nearest by the 1.5 2^52 shift (round-to-nearest mode, no -ffast-math).
  const double kd = (x * (2.0 / 3.14159265358979323846) + 0x1.8p52) - 0x1.8p52;
  const double t = (x - kd * kHi) - kd * kMid;  // exact
  const double r = t - kd * kLo, r_lo = (t - r) - kd * kLo;  // x - k pi/2 = r + r_lo
  const double z = r * r;
  // sin r = r - r^3/3! + ... + r^17/17!, cos r = 1 - r^2/2! + ... + r^18/18! (Horner in z),
  // each with r_lo's first-order term (r_lo cos r, -r_lo sin r) and, in cos, the rounding of
  // 1 - r^2/2 added back.
  constexpr double f3 = 6.0, f5 = f3 * 20, f7 = f5 * 42, f9 = f7 * 72, f11 = f9 * 110, f13 = f11 * 156,
                   f15 = f13 * 210, f17 = f15 * 272;
  constexpr double f4 = 24.0, f6 = f4 * 30, f8 = f6 * 56, f10 = f8 * 90, f12 = f10 * 132, f14 = f12 * 182,
                   f16 = f14 * 240, f18 = f16 * 306;
  const double ps = -1 / f3 + z * (1 / f5 + z * (-1 / f7 + z * (1 / f9 + z * (-1 / f11 + z * (1 / f13 + z * (-1 / f15 + z * (1 / f17)))))));
  const double pc = 1 / f4 + z * (-1 / f6 + z * (1 / f8 + z * (-1 / f10 + z * (1 / f12 + z * (-1 / f14 + z * (1 / f16 + z * (-1 / f18)))))));
  const double hz = 0.5 * z, w = 1.0 - hz;
  const double s = r + ((r * z) * ps + r_lo * w);
  const double c = w + (((1.0 - w) - hz) + ((z * z) * pc - r * r_lo));
  return by_quadrant(static_cast<std::int64_t>(kd), s, c);
}

}  // namespace exo::sim
