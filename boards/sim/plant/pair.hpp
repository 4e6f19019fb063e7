// The plant's name for firmware/core/pair.hpp's two doubles as one SSE2 vector (its load_pair /
// store_pair serve the plant as they are: the plant stores its state in pairs where it is read in
// pairs), and a two-pair compare of its own.
#pragma once
#include "firmware/core/pair.hpp"
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace exo::sim {

using D2 = F64x2;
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
