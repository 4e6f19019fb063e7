// The scalar hook the generated PUMA dynamics (puma_abbrev_dynamics.hpp) is written against:
// K<T>(v) turns a generated coefficient into T. Any T with +, -, * and unary - works; a
// fixed-point type adds an overload of K for itself. store_pair(out, i, a, b) is out[i] = a,
// out[i + 1] = b; the generated functions write their six-element results with it.
#pragma once
#include "firmware/core/pair.hpp"

namespace exo::control::puma::abbrev {

template <class T>
constexpr T K(double v) {
  return T(v);
}

template <class T>
inline void store_pair(T* out, int i, const T& a, const T& b) {
  out[i] = a;
  out[i + 1] = b;
}

// For double, the pair as one 16-byte store: the callers read the six results (or copy them into
// an Eigen vector) by 16-byte loads, which the store buffer forwards from one 16-byte store but
// not from two 8-byte ones (a store-forwarding stall of some 12 cycles per pair). The same values.
inline void store_pair(double* out, int i, double a, double b) { exo::store_pair(out + i, F64x2{a, b}); }

}  // namespace exo::control::puma::abbrev
