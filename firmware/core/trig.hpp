#pragma once
// The firmware's trigonometry without the libm calls on its path: sin and cos together (and two
// angles at once), atan2 and hypot; no heap, no table built at run time. Used where the tick takes
// trig of measured or solved angles (the PUMA's joint trig, link transforms and analytic inverse,
// the exoskeleton model); initialisation keeps the library, and so does the IK's one acos a solve
// (an acos as atan2 of a compensated square root took three times glibc's instructions). Out of
// line in trig.cpp: one copy of each for all its callers (inlined at every call site, the same
// code measured no faster and made the tick's code larger).
//
// Error against the exact value in units in the last place of the result (ulp), measured by
// test_trig on 10^6 arguments of each function and their edge cases with long double references
// (glibc's sinl, atan2l ...: within 2^-11 of a double ulp); the test holds the bound:
//   sin_cos, sin_cos2  measured 0.80 ulp, bound 0.85 (glibc's sin and cos: 0.56)
//   atan2              measured 0.92 ulp, bound 1.0  (glibc's: 0.52)
//   hypot              measured 0.50 ulp, bound 0.55 (glibc's: 0.57)
// and every result at most one ulp from glibc's. The rest of each range takes the library's value
// (so the signed zeros, infinities and NaNs are C's Annex F): sin_cos for |x| >= 2^20 and within
// 2^-30 of a non-zero multiple of pi/2, atan2 where |x| + |y| is outside (2^-900, 2^995) (both
// zero, an infinity, a NaN), hypot where |x| + |y| is outside [2^-500, 2^500] (and not zero).

namespace exo::trig {

struct SinCos {
  double sin, cos;
};

// sin x and cos x; |x| >= 2^20, within 2^-30 of a non-zero multiple of pi/2, infinities and NaN:
// the library's. sin(-0) = -0.
SinCos sin_cos(double x);
// sin_cos of two angles at once (one SSE2 vector: each lane the same operations, so the same bits
// as sin_cos of it).
void sin_cos2(double x0, double x1, SinCos& a, SinCos& b);
// atan2(y, x) in [-pi, pi].
double atan2(double y, double x);
// sqrt(x^2 + y^2).
double hypot(double x, double y);

}  // namespace exo::trig
