// firmware/core/trig.hpp's functions: the reduction, the series and the compensations; what
// each bound rests on is said where it is computed.
#include "firmware/core/trig.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "firmware/core/pair.hpp"

namespace exo::trig {

namespace {

// A constant as T (a double, or both lanes of a vector).
template <class T>
[[gnu::always_inline]] constexpr T k(double c) {
  if constexpr (std::is_same_v<T, double>) {
    return c;
  } else {
    return T{c, c};
  }
}

// pi/2 in three parts for the reduction: kPio2a the double nearest pi/2 with its low 21 mantissa
// bits cleared (32 significant bits), kPio2b the other 21 bits of that double, kPio2c the rest
// of pi/2. For |x| < 2^20 the quadrant count n has at most 20 bits, so n kPio2a and n kPio2b are
// exact, and so are x - n kPio2a and the next difference (multiples of 2^-53 below 1 in
// magnitude, |x| >= pi/4 where n != 0).
constexpr double kPio2 = 0x1.921fb54442d18p+0;
constexpr double kPio2a = std::bit_cast<double>(std::bit_cast<std::uint64_t>(kPio2) & ~std::uint64_t{0x1fffff});
constexpr double kPio2b = kPio2 - kPio2a;
constexpr double kPio2c = 0x1.1a62633145c07p-54;
constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
constexpr double kRound = 0x1.8p52;  // x + 1.5 2^52 - 1.5 2^52: x to the nearest whole number

// 1/n! with its sign as the Taylor series of sin and cos take it.
constexpr double inv_fact(int n) {
  double f = 1.0;
  for (int i = 2; i <= n; ++i) f *= i;
  return ((n / 2) % 2 ? -1.0 : 1.0) / f;
}

// sin and cos of x in [-pi/4, pi/4] + n pi/2: the reduced r + rl = x - n pi/2, the series
// sin r = r + r^3 (-1/3! + ... + r^14/17!) and cos r = 1 - r^2/2 + r^4 (1/4! + ... + r^12/16!)
// (|r| <= pi/4 + 2^-40: the first neglected terms r^19/19! and r^18/18! are below 2^-56 of the
// result), each evaluated by Estrin's scheme in z = r^2 (short dependency chains), with rl's
// first-order terms rl cos r and -rl r and the rounding of 1 - r^2/2 added back; nr holds n in
// its low mantissa bits (two's complement). The same operations on every lane of a vector.
template <class T>
[[gnu::always_inline]] inline void sin_cos_core(T x, T& s, T& c, T& nr, T& n, T& r) {
  nr = x * k<T>(kTwoOverPi) + k<T>(kRound);
  n = nr - k<T>(kRound);
  const T t = (x - n * k<T>(kPio2a)) - n * k<T>(kPio2b);
  r = t - n * k<T>(kPio2c);
  const T rl = (t - r) - n * k<T>(kPio2c);
  const T z = r * r, z2 = z * z, z4 = z2 * z2;
  const T ps = (k<T>(inv_fact(3)) + z * k<T>(inv_fact(5))) + z2 * (k<T>(inv_fact(7)) + z * k<T>(inv_fact(9))) +
               z4 * ((k<T>(inv_fact(11)) + z * k<T>(inv_fact(13))) +
                     z2 * (k<T>(inv_fact(15)) + z * k<T>(inv_fact(17))));
  const T pc = (k<T>(inv_fact(4)) + z * k<T>(inv_fact(6))) + z2 * (k<T>(inv_fact(8)) + z * k<T>(inv_fact(10))) +
               z4 * ((k<T>(inv_fact(12)) + z * k<T>(inv_fact(14))) + z2 * k<T>(inv_fact(16)));
  const T hz = k<T>(0.5) * z, w = k<T>(1.0) - hz;
  s = r + (r * z * ps + rl * w);
  c = w + (((k<T>(1.0) - w) - hz) + (z2 * pc - r * rl));
}

// The quadrant n: n odd swaps sin and cos; the sign of sin is n's bit 1, of cos bit 1 of n + 1.
// One double: a switch (its branch predicted: an angle keeps its quadrant from call to call);
// a vector: the same by masks.
[[gnu::always_inline]] inline SinCos by_quadrant(double nr, double s, double c) {
  switch (std::bit_cast<std::uint64_t>(nr) & 3) {
    case 0: return {s, c};
    case 1: return {c, -s};
    case 2: return {-s, -c};
    default: return {-c, s};
  }
}
[[gnu::always_inline]] inline void by_quadrant(F64x2 nr, F64x2& s, F64x2& c) {
  constexpr std::uint64_t sign = std::uint64_t{1} << 63;
  const U64x2 q = std::bit_cast<U64x2>(nr);
  const U64x2 swap = -(q & 1);  // all ones where n is odd
  const U64x2 sb = std::bit_cast<U64x2>(s), cb = std::bit_cast<U64x2>(c);
  s = std::bit_cast<F64x2>(((cb & swap) | (sb & ~swap)) ^ ((q << 62) & sign));
  c = std::bit_cast<F64x2>(((sb & swap) | (cb & ~swap)) ^ (((q + 1) << 62) & sign));
}

// x within 2^-30 of a non-zero multiple of pi/2: the reduction above leaves r with an error up to
// 2^20 2^-107 (n kPio2c's rounding and pi/2's rest), too much of so small a result; the library's.
[[gnu::always_inline]] inline bool near_axis(double n, double r) { return n != 0.0 && std::fabs(r) < 0x1p-30; }

[[gnu::cold, gnu::noinline]] SinCos sin_cos_libm(double x) { return {std::sin(x), std::cos(x)}; }
[[gnu::cold, gnu::noinline]] double atan2_libm(double y, double x) { return std::atan2(y, x); }
[[gnu::cold, gnu::noinline]] double hypot_libm(double x, double y) { return std::hypot(x, y); }

// atan(j/16) as hi + lo (hi the double nearest, lo the double nearest the rest), j = 0 .. 16;
// j = 1 is not used (atan2's reduction takes j = 0 below 3/32).
struct HiLo {
  double hi, lo;
};
constexpr HiLo kAtanJ16[17] = {
    {0x0p+0, 0x0p+0},
    {0x1.ff55bb72cfdeap-5, -0x1.c934d86d23f1dp-60},
    {0x1.fd5ba9aac2f6ep-4, -0x1.cd37686760c17p-59},
    {0x1.7b97b4bce5b02p-3, 0x1.347b0b4f881cap-58},
    {0x1.f5b75f92c80ddp-3, 0x1.8ab6e3cf7afbdp-57},
    {0x1.362773707ebccp-2, -0x1.963a544b672d8p-57},
    {0x1.6f61941e4def1p-2, -0x1.c63aae6f6e918p-56},
    {0x1.a64eec3cc23fdp-2, -0x1.24dec1b50b7ffp-56},
    {0x1.dac670561bb4fp-2, 0x1.a2b7f222f65e2p-56},
    {0x1.0657e94db30dp-1, -0x1.d5b495f6349e6p-56},
    {0x1.1e00babdefeb4p-1, -0x1.928df287a668fp-58},
    {0x1.345f01cce37bbp-1, 0x1.1021137c71102p-55},
    {0x1.4978fa3269ee1p-1, 0x1.2419a87f2a458p-56},
    {0x1.5d58987169b18p-1, 0x1.0028e4bc5e7cap-57},
    {0x1.700a7c5784634p-1, -0x1.8c34d25aadef6p-56},
    {0x1.819d0b7158a4dp-1, -0x1.bf76229d3b917p-56},
    {0x1.921fb54442d18p-1, 0x1.1a62633145c07p-55},
};
constexpr double kPio2Lo = 0x1.1a62633145c07p-54, kPi = 0x1.921fb54442d18p+1, kPiLo = 0x1.1a62633145c07p-53;

// atan2(y, x) for x, y not both zero and |x| + |y| in (2^-900, 2^995). With n = min(|x|, |y|),
// m = max: a = n / m in [0, 1] and its rounding error a_lo = (n - a m) / m (a m exactly by
// Dekker's product: a and m split in halves of 26 bits), the nearest c = j/16 (j = 0 below
// a = 3/32, so t stays under a third of the result) and t = (a - c) / (1 + a c) (a - c exact),
// |t| <= 1/32 or t = a < 3/32: atan(a + a_lo) = atan c + atan t + a_lo / (1 + a c) (the last
// within 3 % of a_lo / (1 + a^2)), atan t = t - t^3/3 + ... - t^15/15 (the first neglected term
// below 2^-56 of t). The quadrant as K + s atan a (K = 0, pi/2 or pi, s = +-1), K's and atan c's
// high parts added exactly (Fast2Sum: |K| >= atan c where K != 0), every low part after them;
// the sign of y last.
[[gnu::always_inline]] inline void split26(double v, double& hi, double& lo) {
  const double p = v * 134217729.0;  // 2^27 + 1
  hi = p - (p - v);
  lo = v - hi;
}
[[gnu::always_inline]] inline double atan2_finite(double y, double x) {
  const double ax = std::fabs(x), ay = std::fabs(y);
  const bool swap = ay > ax;
  const double n = swap ? ax : ay, m = swap ? ay : ax;
  const double a = n / m, inv_m = 1.0 / m;  // the two divisions side by side
  double ah, al, mh, ml;
  split26(a, ah, al);
  split26(m, mh, ml);
  const double am = a * m;
  const double am_err = ((ah * mh - am) + ah * ml + al * mh) + al * ml;
  const double rem = (n - am) - am_err;  // n - a m, exactly
  // j = round(16 a) by the 1.5 2^52 shift (its low bits), c = j/16 from the shifted value
  // itself (no conversion on the chain); j = 0 below 3/32.
  const bool small = a < 0x1.8p-4;
  const double ja = a * 16.0 + kRound;
  const int j = small ? 0 : static_cast<int>(std::bit_cast<std::uint64_t>(ja) & 31);
  const double c = small ? 0.0 : (ja - kRound) * 0x1p-4;
  const double den = 1.0 + a * c;
  const double t = (a - c) / den;
  const double corr = (rem * inv_m) * (1.0 / den);  // a_lo / (1 + a c); its division beside t's
  const double z = t * t, z2 = z * z, z4 = z2 * z2;
  const double p = (-1.0 / 3 + z * (1.0 / 5)) + z2 * (-1.0 / 7 + z * (1.0 / 9)) +
                   z4 * ((-1.0 / 11 + z * (1.0 / 13)) + z2 * (-1.0 / 15));
  const double at = t + (t * z * p + corr);
  const bool neg_x = std::signbit(x);
  // swap: pi/2 - atan a (x >= 0) or pi/2 + atan a (x < 0); else atan a or pi - atan a.
  const double kh = swap ? kPio2 : (neg_x ? kPi : 0.0);
  const double kl = swap ? kPio2Lo : (neg_x ? kPiLo : 0.0);
  const double sg = swap != neg_x ? -1.0 : 1.0;
  const double sh = sg * kAtanJ16[j].hi;
  const double hi = kh + sh;
  const double e = sh - (hi - kh);
  const double r = hi + (e + (kl + sg * (kAtanJ16[j].lo + at)));
  return std::copysign(r, y);
}

}  // namespace

SinCos sin_cos(double x) {
  if (!(std::fabs(x) < 0x1p20)) [[unlikely]]
    return sin_cos_libm(x);
  double s, c, nr, n, r;
  sin_cos_core(x, s, c, nr, n, r);
  if (near_axis(n, r)) [[unlikely]]
    return sin_cos_libm(x);
  if (x == 0.0) [[unlikely]]
    return {x, 1.0};  // sin(-0) = -0
  return by_quadrant(nr, s, c);
}

void sin_cos2(double x0, double x1, SinCos& a, SinCos& b) {
  if (!(std::fabs(x0) < 0x1p20 && std::fabs(x1) < 0x1p20)) [[unlikely]] {
    a = sin_cos(x0);
    b = sin_cos(x1);
    return;
  }
  F64x2 s, c, nr, n, r;
  sin_cos_core(F64x2{x0, x1}, s, c, nr, n, r);
  if (near_axis(n[0], r[0]) || near_axis(n[1], r[1]) || x0 == 0.0 || x1 == 0.0) [[unlikely]] {
    a = sin_cos(x0);
    b = sin_cos(x1);
    return;
  }
  by_quadrant(nr, s, c);
  a = {s[0], c[0]};
  b = {s[1], c[1]};
}

double atan2(double y, double x) {
  const double s = std::fabs(x) + std::fabs(y);  // NaN, infinities, zeros: not inside
  if (!(s > 0x1p-900 && s < 0x1p995)) [[unlikely]]
    return atan2_libm(y, x);
  return atan2_finite(y, x);
}

// x^2 + y^2 = s + s_err (Dekker's products, TwoSum), h = sqrt(s) and its
// correction (s + s_err - h^2) / (2 h) added; where a square could overflow or lose its
// precision (|x| + |y| outside [2^-500, 2^500], infinities, NaN; not zero), the library's.
double hypot(double x, double y) {
  const double ax = std::fabs(x), ay = std::fabs(y), sum = ax + ay;
  if (!(sum <= 0x1p500 && (sum >= 0x1p-500 || sum == 0.0))) [[unlikely]]
    return hypot_libm(x, y);
  if (sum == 0.0) return 0.0;
  double xh, xl, yh, yl;
  split26(ax, xh, xl);
  split26(ay, yh, yl);
  const double xx = ax * ax, xx_err = ((xh * xh - xx) + 2.0 * xh * xl) + xl * xl;
  const double yy = ay * ay, yy_err = ((yh * yh - yy) + 2.0 * yh * yl) + yl * yl;
  const double s = xx + yy, bp = s - xx;
  const double s_err = ((xx - (s - bp)) + (yy - bp)) + (xx_err + yy_err);
  const double h = std::sqrt(s);
  double hh_hi, hh_lo;
  split26(h, hh_hi, hh_lo);
  const double hh = h * h, hh_err = ((hh_hi * hh_hi - hh) + 2.0 * hh_hi * hh_lo) + hh_lo * hh_lo;
  return h + (((s - hh) - hh_err) + s_err) / (2.0 * h);
}

}  // namespace exo::trig
