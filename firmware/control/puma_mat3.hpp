// Eigen's 3x3 products written out in its own order of operations (Eigen 3.4's; the same bits on
// random inputs when this was written, and every scenario's logs unchanged), so that GCC inlines
// them (the PUMA kinematics, the F/T's rotation to the base): in a column of A B (and in A v) rows
// 0 and 1 are one SSE2 packet summed over k = 0, 1, 2, row 2 a scalar a0 b0 + (a1 b1 + a2 b2); each
// entry of A^T v is summed over k = 0, 1, 2. Forced inline: GCC -O2 kept them as calls.
#pragma once
#include "firmware/control/puma_rne.hpp"
#include "firmware/control/puma_scalar.hpp"

namespace exo::control::puma::mat3 {

// Rows 0 and 1 of A b as the packet they are (each lane (a(i, 0) b0 + a(i, 1) b1) + a(i, 2) b2),
// row 2 a scalar: written as two scalars and read back as one packet, they were a
// store-forwarding stall on every product. The packet stored as one 16-byte store (as the
// vector's readers load it, 16 bytes then 8): as two scalars GCC was free to merge the second
// with a neighbour's first into a 16-byte store across two vectors (FtConditioner's wrench: its
// torque then read by a load that two stores cover, a stall).
[[gnu::always_inline]] inline void mul_into(const Mat3& a, const double* b, double* r) {
  const Eigen::Vector2d r01 = (a.col(0).head<2>() * b[0] + a.col(1).head<2>() * b[1]) + a.col(2).head<2>() * b[2];
  abbrev::store_pair(r, 0, r01[0], r01[1]);
  r[2] = a(2, 0) * b[0] + (a(2, 1) * b[1] + a(2, 2) * b[2]);
}
[[gnu::always_inline]] inline Vec3 mul(const Mat3& a, const Vec3& b) {
  Vec3 r;
  mul_into(a, b.data(), r.data());
  return r;
}
[[gnu::always_inline]] inline Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 r;
  for (int j = 0; j < 3; ++j) mul_into(a, b.data() + 3 * j, r.data() + 3 * j);
  return r;
}
[[gnu::always_inline]] inline Vec3 mul_t(const Mat3& a, const Vec3& b) {
  return Vec3((a(0, 0) * b[0] + a(1, 0) * b[1]) + a(2, 0) * b[2], (a(0, 1) * b[0] + a(1, 1) * b[1]) + a(2, 1) * b[2],
              (a(0, 2) * b[0] + a(1, 2) * b[1]) + a(2, 2) * b[2]);
}
// A^T B: each entry summed over k = 0, 1, 2, as Eigen sums it.
[[gnu::always_inline]] inline Mat3 mul_t(const Mat3& a, const Mat3& b) {
  Mat3 r;
  for (int j = 0; j < 3; ++j) r.col(j) = mul_t(a, Vec3(b.col(j)));
  return r;
}

}  // namespace exo::control::puma::mat3
