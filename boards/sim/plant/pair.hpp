// Two doubles as one SSE2 vector (GCC's vector extension): the plant's lane-wise code computes
// two joints or two coordinates per operation, each lane the scalar operations in their order.
// load_pair / store_pair move two adjacent doubles of an array with one 16-byte access: the
// plant stores its state in pairs where it is read in pairs, so the loads are forwarded from
// those stores (two 8-byte stores read by one 16-byte load would stall).
#pragma once
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace exo::sim {

using D2 = double __attribute__((vector_size(16)));

[[gnu::always_inline]] inline D2 load_pair(const double* v) {
  D2 x;
  std::memcpy(&x, v, sizeof x);
  return x;
}
[[gnu::always_inline]] inline void store_pair(double* v, D2 x) { std::memcpy(v, &x, sizeof x); }
// a == b and c == d in both lanes (== of doubles: 0.0 equals -0.0, a NaN equals nothing), by the
// compares' sign mask (GCC's generic test of a lane mask renormalises each lane first).
[[gnu::always_inline]] inline bool both_equal(D2 a, D2 b, D2 c, D2 d) {
#if defined(__SSE2__)
  return _mm_movemask_pd(_mm_and_pd(_mm_cmpeq_pd(a, b), _mm_cmpeq_pd(c, d))) == 3;
#else
  return a[0] == b[0] && a[1] == b[1] && c[0] == d[0] && c[1] == d[1];
#endif
}

}  // namespace exo::sim
