#pragma once
// x clamped to [lo, hi] as std::fmax(lo, std::fmin(hi, x)) gives it, inline (x86-64's libm fmin
// and fmax are calls, which GCC inlines only with -ffinite-math-only): the same value for every x,
// NaN included (fmin gives hi), for lo < 0 < hi (and for lo = -hi with hi >= 0: the two sides'
// comparisons pick as fmin and fmax do).

namespace exo {

inline double clamp_between(double lo, double hi, double x) {
  const double y = !(x <= hi) ? hi : x;
  return lo > y ? lo : y;
}

}  // namespace exo
