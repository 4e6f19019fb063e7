// Two doubles as one SSE2 vector (GCC's vector extension): the plant's lane-wise code computes
// two joints or two coordinates per operation, each lane the scalar operations in their order.
// load_pair / store_pair move two adjacent doubles of an array with one 16-byte access: the
// plant stores its state in pairs where it is read in pairs, so the loads are forwarded from
// those stores (two 8-byte stores read by one 16-byte load would stall).
#pragma once
#include <cstring>

namespace exo::sim {

using D2 = double __attribute__((vector_size(16)));

[[gnu::always_inline]] inline D2 load_pair(const double* v) {
  D2 x;
  std::memcpy(&x, v, sizeof x);
  return x;
}
[[gnu::always_inline]] inline void store_pair(double* v, D2 x) { std::memcpy(v, &x, sizeof x); }

}  // namespace exo::sim
