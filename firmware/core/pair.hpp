// Two doubles as one SSE2 vector (GCC's and Clang's vector extension): lane-wise code computes two
// joints, rows or coordinates per operation, each lane the scalar operations in their order (the
// same bits). load_pair / store_pair move two adjacent doubles of an array with one 16-byte
// access: a pair stored as the pair it is later read as is forwarded from the store (two 8-byte
// stores read back by one 16-byte load would stall the load). Used by the firmware's PUMA code
// and trig and by the sim plant.
#pragma once
#include <cstdint>
#include <cstring>

namespace exo {

using F64x2 = double __attribute__((vector_size(16)));
using I64x2 = std::int64_t __attribute__((vector_size(16)));   // a compare of two F64x2: -1 or 0 per lane
using U64x2 = std::uint64_t __attribute__((vector_size(16)));  // their bits, for lane masks and signs

[[gnu::always_inline]] inline F64x2 load_pair(const double* v) {
  F64x2 x;
  std::memcpy(&x, v, sizeof x);
  return x;
}
[[gnu::always_inline]] inline void store_pair(double* v, F64x2 x) { std::memcpy(v, &x, sizeof x); }

}  // namespace exo
