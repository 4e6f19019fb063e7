#pragma once
// Rounding to a whole number without the libm call (x86-64 without SSE4.1: std::floor, std::lround
// and std::llround are calls) and without a branch on the fraction (a noisy input's fraction is
// random: a branch on it mispredicts half the time).
//
// Below 2^52 in magnitude the truncation t and the remainder x - t are exact; at and above it x is
// whole already. The rest (beyond 2^52 or 2^62, infinities, NaN) takes the library's path.
#include <cmath>
#include <cstdint>

namespace exo {

// std::floor(x) for every x but -0.0 (here +0.0): for a result compared or converted to an integer.
inline double floor_whole(double x) {
  if (!(std::fabs(x) < 0x1p52)) [[unlikely]] return std::floor(x);
  const auto t = static_cast<std::int64_t>(x);  // toward zero; x < 0 with a fraction: one less
  return static_cast<double>(t - static_cast<std::int64_t>(static_cast<double>(t) > x));
}

// std::llround(x) (half away from zero), the same value for every x.
inline std::int64_t round_half_away(double x) {
  if (!(std::fabs(x) < 0x1p62)) [[unlikely]] return static_cast<std::int64_t>(std::llround(x));
  const auto t = static_cast<std::int64_t>(x);
  const double frac = x - static_cast<double>(t);
  return t + static_cast<std::int64_t>(frac >= 0.5) - static_cast<std::int64_t>(frac <= -0.5);
}

}  // namespace exo
