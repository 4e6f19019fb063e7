// Fixed-point scalar for the control laws: q16_16 (signed Q15.16 on int32, 64-bit intermediates).
//
// Range [-32768, 32768 - 2^-16], resolution 2^-16 = 1.53e-5. Every operation saturates at the
// range ends instead of wrapping (a saturated force is clamped later; a wrapped one would flip
// sign). Multiplication and division round to nearest. Construction from double is constexpr
// (round to nearest, saturating, NaN -> 0) so gains are compile-time constants.
//
// sin/cos: a 257-entry quarter-wave table (Q30) with linear interpolation. Error bound against
// std::sin for any q16_16 input: |err| <= 2.0e-5 (interpolation h^2/8 = 4.7e-6, the table's and
// the result's rounding 7.6e-6, the range reduction 2^-30 rad); checked in test_fixed_point.
// sqrt: exact floor of the integer square root, |err| <= 2^-16.
//
// The control laws are templates on the scalar; exo::scalar:: provides the same functions for
// double and for q16_16 so a law compiles for both.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace exo {

template <int Frac>
class Fixed {
  static_assert(Frac > 0 && Frac < 31, "fraction bits");

 public:
  using raw_type = std::int32_t;
  static constexpr int kFracBits = Frac;
  static constexpr std::int64_t kOne = std::int64_t{1} << Frac;
  static constexpr raw_type kRawMax = std::numeric_limits<raw_type>::max();
  static constexpr raw_type kRawMin = std::numeric_limits<raw_type>::min();

  constexpr Fixed() = default;
  // Implicit from double so that mixed expressions in the templated laws read naturally.
  constexpr Fixed(double v) : raw_(from_double_raw(v)) {}  // NOLINT(google-explicit-constructor)
  constexpr Fixed(int v) : raw_(sat(static_cast<std::int64_t>(v) * kOne)) {}  // NOLINT

  static constexpr Fixed from_raw(raw_type r) {
    Fixed f;
    f.raw_ = r;
    return f;
  }
  constexpr raw_type raw() const { return raw_; }
  constexpr double to_double() const { return static_cast<double>(raw_) / static_cast<double>(kOne); }
  explicit constexpr operator double() const { return to_double(); }

  static constexpr Fixed max() { return from_raw(kRawMax); }
  static constexpr Fixed min() { return from_raw(kRawMin); }
  static constexpr Fixed epsilon() { return from_raw(1); }

  static constexpr raw_type sat(std::int64_t v) {
    if (v > kRawMax) return kRawMax;
    if (v < kRawMin) return kRawMin;
    return static_cast<raw_type>(v);
  }

  friend constexpr Fixed operator+(Fixed a, Fixed b) {
    return from_raw(sat(static_cast<std::int64_t>(a.raw_) + b.raw_));
  }
  friend constexpr Fixed operator-(Fixed a, Fixed b) {
    return from_raw(sat(static_cast<std::int64_t>(a.raw_) - b.raw_));
  }
  friend constexpr Fixed operator-(Fixed a) { return from_raw(sat(-static_cast<std::int64_t>(a.raw_))); }
  friend constexpr Fixed operator*(Fixed a, Fixed b) {
    const std::int64_t p = static_cast<std::int64_t>(a.raw_) * b.raw_;
    return from_raw(sat(round_shift(p, Frac)));
  }
  friend constexpr Fixed operator/(Fixed a, Fixed b) {
    if (b.raw_ == 0) return a.raw_ >= 0 ? max() : min();
    // Rounded quotient of (a << Frac) / b; |a << Frac| < 2^47, no overflow.
    const std::int64_t n = static_cast<std::int64_t>(a.raw_) * kOne;
    const std::int64_t d = b.raw_;
    const std::int64_t half = (d > 0 ? d : -d) / 2;
    // Push the numerator away from zero by half the divisor; division truncates toward zero.
    const std::int64_t q = (n + (n >= 0 ? half : -half)) / d;
    return from_raw(sat(q));
  }
  constexpr Fixed& operator+=(Fixed b) { return *this = *this + b; }
  constexpr Fixed& operator-=(Fixed b) { return *this = *this - b; }
  constexpr Fixed& operator*=(Fixed b) { return *this = *this * b; }
  constexpr Fixed& operator/=(Fixed b) { return *this = *this / b; }

  friend constexpr bool operator==(Fixed a, Fixed b) { return a.raw_ == b.raw_; }
  friend constexpr auto operator<=>(Fixed a, Fixed b) { return a.raw_ <=> b.raw_; }

 private:
  static constexpr std::int64_t round_shift(std::int64_t v, int s) {
    // Round half away from zero; arithmetic on the magnitude avoids implementation-defined shifts.
    const std::int64_t half = std::int64_t{1} << (s - 1);
    return v >= 0 ? (v + half) >> s : -((-v + half) >> s);
  }
  static constexpr raw_type from_double_raw(double v) {
    if (!(v == v)) return 0;  // NaN
    const double s = v * static_cast<double>(kOne);
    if (s >= static_cast<double>(kRawMax)) return kRawMax;
    if (s <= static_cast<double>(kRawMin)) return kRawMin;
    return static_cast<raw_type>(s >= 0 ? s + 0.5 : s - 0.5);
  }

  raw_type raw_ = 0;
};

using q16_16 = Fixed<16>;

namespace fixed_detail {

// Constexpr sine of x in [0, pi/2] by its Taylor series (|err| < 1e-16 there); only used to
// build the table at compile time.
constexpr double taylor_sin(double x) {
  double term = x;
  double sum = x;
  for (int n = 1; n < 14; ++n) {
    term *= -x * x / static_cast<double>((2 * n) * (2 * n + 1));
    sum += term;
  }
  return sum;
}

inline constexpr int kTableBits = 8;  // 256 intervals per quarter wave
inline constexpr int kTableSize = (1 << kTableBits) + 1;
inline constexpr double kPi = 3.14159265358979323846;

constexpr std::array<std::int32_t, kTableSize> make_quarter_sine() {
  std::array<std::int32_t, kTableSize> t{};
  for (int i = 0; i < kTableSize; ++i) {
    const double v = taylor_sin(kPi / 2 * static_cast<double>(i) / static_cast<double>(kTableSize - 1));
    const double s = v * 1073741824.0;  // Q30
    t[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(s + 0.5);
  }
  return t;
}
inline constexpr std::array<std::int32_t, kTableSize> kQuarterSineQ30 = make_quarter_sine();

// sin of a q16_16 angle [rad]. The angle is reduced to a phase in units of 2^-32 turns.
constexpr q16_16 sin_q16(q16_16 x) {
  // phase = x / (2 pi) in Q32 turns; 1/(2 pi) in Q48 keeps the error below 2^-30 rad for any input.
  constexpr std::int64_t kInvTwoPiQ48 = static_cast<std::int64_t>(281474976710656.0 / (2.0 * kPi) + 0.5);
  // x.raw() is Q16; x.raw() * inv (Q48) is Q64; >> 32 gives Q32 turns (mod 2^32 = mod one turn).
  // The product fits in int64 only partially: split into high and low parts to keep the modulus.
  const std::int64_t r = x.raw();
  const std::uint64_t mag = static_cast<std::uint64_t>(r >= 0 ? r : -r);
  const std::uint64_t inv = static_cast<std::uint64_t>(kInvTwoPiQ48);
  const std::uint64_t lo = (mag * (inv & 0xFFFFFFFFull));
  const std::uint64_t hi = (mag * (inv >> 32));
  // turns_q32 = (mag * inv) >> 32 mod 2^32 = (hi + (lo >> 32)) mod 2^32 (plus rounding of lo)
  std::uint32_t phase = static_cast<std::uint32_t>(hi + (lo >> 32) + ((lo >> 31) & 1u));
  if (r < 0) phase = static_cast<std::uint32_t>(0u - phase);
  // Quadrant (2 bits), index (8 bits), fraction (22 bits).
  const std::uint32_t quadrant = phase >> 30;
  const std::uint32_t in_q = phase & 0x3FFFFFFFu;
  constexpr int kFracShift = 30 - kTableBits;
  std::uint32_t idx = in_q >> kFracShift;
  std::int64_t frac = static_cast<std::int64_t>(in_q & ((1u << kFracShift) - 1u));
  const bool mirror = (quadrant & 1u) != 0;
  std::int64_t a, b;
  if (!mirror) {
    a = kQuarterSineQ30[idx];
    b = kQuarterSineQ30[idx + 1];
  } else {
    // sin(pi/2 + t) = sin(pi/2 - t): walk the table backwards.
    a = kQuarterSineQ30[static_cast<std::size_t>(kTableSize - 1) - idx];
    b = kQuarterSineQ30[static_cast<std::size_t>(kTableSize - 2) - idx];
  }
  const std::int64_t v30 = a + (((b - a) * frac) >> kFracShift);
  std::int64_t v16 = (v30 + (std::int64_t{1} << 13)) >> 14;
  if (quadrant >= 2) v16 = -v16;
  return q16_16::from_raw(static_cast<std::int32_t>(v16));
}

constexpr std::uint64_t isqrt64(std::uint64_t v) {
  std::uint64_t res = 0;
  std::uint64_t bit = std::uint64_t{1} << 62;
  while (bit > v) bit >>= 2;
  while (bit != 0) {
    if (v >= res + bit) {
      v -= res + bit;
      res = (res >> 1) + bit;
    } else {
      res >>= 1;
    }
    bit >>= 2;
  }
  return res;
}

}  // namespace fixed_detail

// A small constant factor (|k| <= 1, e.g. a time step): q16_16 cannot hold 1e-3 to better than
// 0.7 %, so the factor is kept in Q32 and applied with a 64-bit product (relative error 2^-32).
struct FineGain {
  double value = 0.0;
  std::int64_t q32 = 0;
  constexpr FineGain() = default;
  constexpr explicit FineGain(double v)
      : value(v), q32(static_cast<std::int64_t>((v > 1.0 ? 1.0 : (v < -1.0 ? -1.0 : v)) * 4294967296.0)) {}
};

// The scalar functions the templated laws use, for double and for q16_16.
namespace scalar {

inline double sin(double x) { return std::sin(x); }
inline double cos(double x) { return std::cos(x); }
inline double sqrt(double x) { return x > 0.0 ? std::sqrt(x) : 0.0; }
inline constexpr double abs(double x) { return x < 0.0 ? -x : x; }
inline constexpr double to_double(double x) { return x; }

constexpr q16_16 sin(q16_16 x) { return fixed_detail::sin_q16(x); }
constexpr q16_16 cos(q16_16 x) {
  return fixed_detail::sin_q16(x + q16_16::from_raw(102944));  // + pi/2 (102943.7 LSB)
}
constexpr q16_16 sqrt(q16_16 x) {
  if (x.raw() <= 0) return q16_16{};
  const std::uint64_t v = static_cast<std::uint64_t>(x.raw()) << 16;
  return q16_16::from_raw(static_cast<std::int32_t>(fixed_detail::isqrt64(v)));
}
constexpr q16_16 abs(q16_16 x) { return x.raw() < 0 ? -x : x; }
constexpr double to_double(q16_16 x) { return x.to_double(); }

inline constexpr double mul(double x, FineGain g) { return x * g.value; }
constexpr q16_16 mul(q16_16 x, FineGain g) {
  const std::int64_t p = static_cast<std::int64_t>(x.raw()) * g.q32;  // < 2^63
  const std::int64_t r = p >= 0 ? (p + (std::int64_t{1} << 31)) >> 32 : -((-p + (std::int64_t{1} << 31)) >> 32);
  return q16_16::from_raw(q16_16::sat(r));
}

template <class T>
constexpr T min(T a, T b) {
  return b < a ? b : a;
}
template <class T>
constexpr T max(T a, T b) {
  return a < b ? b : a;
}
template <class T>
constexpr T clamp(T v, T lo, T hi) {
  return v < lo ? lo : (hi < v ? hi : v);
}

}  // namespace scalar
}  // namespace exo
