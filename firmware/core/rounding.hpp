#pragma once
// Rounding half away from zero without the libm call (x86-64: std::lround and std::llround are
// calls) and without a branch on the fraction (a noisy input's fraction is random: a branch on it
// mispredicts half the time).
//
// Below 2^52 in magnitude the truncation t and the remainder x - t are exact; at and above it x is
// whole already. The rest (beyond 2^62, infinities, NaN) takes the library's path.
// (std::floor is left to libm: its SSE4.1 roundsd measured faster than the same floor done inline
// with two conversions.)
#include <cmath>
#include <cstdint>

namespace exo {

// std::llround(x) (half away from zero), the same value for every x.
inline std::int64_t round_half_away(double x) {
  if (!(std::fabs(x) < 0x1p62)) [[unlikely]] return static_cast<std::int64_t>(std::llround(x));
  const auto t = static_cast<std::int64_t>(x);
  const double frac = x - static_cast<double>(t);
  return t + static_cast<std::int64_t>(frac >= 0.5) - static_cast<std::int64_t>(frac <= -0.5);
}

}  // namespace exo
