// sin and cos of an angle in radians, together and without the library call: the arm's six joint
// angles and the exoskeleton's two arc angles on every arm step (angles in turns: turns.hpp). The
// nearest quarter turn k by rounding x 2/pi, the rest r = x - k pi/2 with pi/2 in three parts (the
// first two short enough that k times them is exact) as r + r_lo, then the Taylor series of sin r
// and cos r on [-pi/4, pi/4] to degree 17 and 18 (the first neglected terms below 1e-19) with
// r_lo's first-order terms. Within 0.8 ulp of the exact value over +-20 rad (glibc's: 0.52;
// test_sim_plant's SimSinCos), in about half of glibc's sin and cos instructions. |x| >= 2^20
// (and NaN, inf) goes to the library. sin_cos2: two angles in one SSE2 vector, each lane bit for
// bit sin_cos (the same operations in the same order: sin_cos_core for both).
#pragma once
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "boards/sim/plant/pair.hpp"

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

// sin_cos_core's constants. pi/2 = kHi + kMid + kLo: kHi the double nearest pi/2 with its last
// 21 mantissa bits cleared, kMid the rest of that double (at most 21 significant bits), kLo pi/2
// minus that double. The series' coefficients: sin r = r - r^3/3! + ... + r^17/17!, cos r =
// 1 - r^2/2! + ... + r^18/18! (the first neglected terms below 1e-19).
namespace sincos_detail {
constexpr double kHalfPi = 1.57079632679489661923;  // the double nearest pi/2
constexpr double kHi = std::bit_cast<double>(std::bit_cast<std::uint64_t>(kHalfPi) & ~((std::uint64_t{1} << 21) - 1));
constexpr double f3 = 6.0, f5 = f3 * 20, f7 = f5 * 42, f9 = f7 * 72, f11 = f9 * 110, f13 = f11 * 156, f15 = f13 * 210,
                 f17 = f15 * 272;
constexpr double f4 = 24.0, f6 = f4 * 30, f8 = f6 * 56, f10 = f8 * 90, f12 = f10 * 132, f14 = f12 * 182,
                 f16 = f14 * 240, f18 = f16 * 306;
enum K : int { kTwoByPi, kShift, kPiHi, kPiMid, kPiLo, kS3, kS5, kS7, kS9, kS11, kS13, kS15, kS17, kC4, kC6, kC8,
               kC10, kC12, kC14, kC16, kC18, kOne, kHalf, kCount };
constexpr double kValue[kCount] = {2.0 / 3.14159265358979323846, 0x1.8p52, kHi, kHalfPi - kHi, 6.123233995736766036e-17,
                                   -1 / f3, 1 / f5, -1 / f7, 1 / f9, -1 / f11, 1 / f13, -1 / f15, 1 / f17,
                                   1 / f4, -1 / f6, 1 / f8, -1 / f10, 1 / f12, -1 / f14, 1 / f16, -1 / f18,
                                   1.0, 0.5};
}  // namespace sincos_detail

// The constants in both lanes, defined out of line (sincos.cpp): the compiler loads each as one
// vector (or uses it from memory) instead of building it from a double at each use.
extern const std::array<D2, sincos_detail::kCount> kSinCosVec;

// Constant i as a double, or as the vector of it.
template <class T>
[[gnu::always_inline]] inline T sc_k(sincos_detail::K i) {
  if constexpr (std::is_same_v<T, double>) {
    return sincos_detail::kValue[i];
  } else {
    return kSinCosVec[i];
  }
}

// The reduction and the two series on r, for a double or a vector of doubles (the same
// operations in the same order on every lane). y is x 2/pi shifted by 1.5 2^52: its low mantissa
// bits hold the quadrant k (two's complement).
template <class T>
[[gnu::always_inline]] inline void sin_cos_core(T x, T& y, T& s, T& c) {
  using namespace sincos_detail;
  const T shift = sc_k<T>(kShift);
  // Round to nearest by the 1.5 2^52 shift (round-to-nearest mode, no -ffast-math).
  y = x * sc_k<T>(kTwoByPi) + shift;
  const T kd = y - shift;
  const T t = (x - kd * sc_k<T>(kPiHi)) - kd * sc_k<T>(kPiMid);  // exact
  const T r = t - kd * sc_k<T>(kPiLo), r_lo = (t - r) - kd * sc_k<T>(kPiLo);  // x - k pi/2 = r + r_lo
  const T z = r * r;
  // Horner in z, each series with r_lo's first-order term (r_lo cos r, -r_lo sin r) and, in cos,
  // the rounding of 1 - r^2/2 added back.
  const T ps = sc_k<T>(kS3) + z * (sc_k<T>(kS5) + z * (sc_k<T>(kS7) + z * (sc_k<T>(kS9) + z * (sc_k<T>(kS11) + z * (sc_k<T>(kS13) + z * (sc_k<T>(kS15) + z * sc_k<T>(kS17)))))));
  const T pc = sc_k<T>(kC4) + z * (sc_k<T>(kC6) + z * (sc_k<T>(kC8) + z * (sc_k<T>(kC10) + z * (sc_k<T>(kC12) + z * (sc_k<T>(kC14) + z * (sc_k<T>(kC16) + z * sc_k<T>(kC18)))))));
  const T one = sc_k<T>(kOne);
  const T hz = sc_k<T>(kHalf) * z, w = one - hz;
  s = r + ((r * z) * ps + r_lo * w);
  c = w + (((one - w) - hz) + ((z * z) * pc - r * r_lo));
}

[[gnu::always_inline]] inline SinCos sin_cos(double x) {
  if (x == 0.0) return {x, 1.0};  // sin(-0) = -0
  if (!(std::fabs(x) < 0x1p20)) return {std::sin(x), std::cos(x)};
  double y, s, c;
  sin_cos_core(x, y, s, c);
  return by_quadrant(static_cast<std::int64_t>(y - 0x1.8p52), s, c);
}

// Two at once, each lane bit for bit sin_cos (one SSE2 vector: half the instructions, and the
// two series' latencies overlap): the quadrant rotation by masks instead of the switch. The
// results as the vectors {sin x0, sin x1} and {cos x0, cos x1} (a caller that keeps pairs stores
// each with one store), or as two SinCos.
[[gnu::always_inline]] inline void sin_cos2(double x0, double x1, D2& sin2, D2& cos2) {
  const D2 x{x0, x1};
  if (!(std::fabs(x0) < 0x1p20 && std::fabs(x1) < 0x1p20)) {  // out of the series' range (or NaN): sin_cos
    const SinCos a = sin_cos(x0), b = sin_cos(x1);
    sin2 = D2{a.sin, b.sin};
    cos2 = D2{a.cos, b.cos};
    return;
  }
  D2 y, s, c;
  sin_cos_core(x, y, s, c);
  const U64x2 k = std::bit_cast<U64x2>(y);
  const U64x2 odd = -(k & 1), half = -((k >> 1) & 1);  // all ones where k's bit 0, bit 1 is set
  constexpr U64x2 kSign{std::uint64_t{1} << 63, std::uint64_t{1} << 63};
  const U64x2 si = std::bit_cast<U64x2>(s), ci = std::bit_cast<U64x2>(c);
  // k odd: (c, -s); then k's bit 1: both negated.
  U64x2 so = (ci & odd) | (si & ~odd), co = ((si ^ kSign) & odd) | (ci & ~odd);
  so ^= half & kSign;
  co ^= half & kSign;
  // x == 0: (x, 1) as sin_cos (sin(-0) = -0).
  const U64x2 zero = std::bit_cast<U64x2>(x == 0.0);
  so = (std::bit_cast<U64x2>(x) & zero) | (so & ~zero);
  co = (std::bit_cast<U64x2>(kSinCosVec[sincos_detail::kOne]) & zero) | (co & ~zero);
  sin2 = std::bit_cast<D2>(so);
  cos2 = std::bit_cast<D2>(co);
}
[[gnu::always_inline]] inline void sin_cos2(double x0, double x1, SinCos& a, SinCos& b) {
  D2 s, c;
  sin_cos2(x0, x1, s, c);
  a = {s[0], c[0]};
  b = {s[1], c[1]};
}

}  // namespace exo::sim
