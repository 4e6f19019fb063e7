// The scalar hook the generated PUMA dynamics (puma_abbrev_dynamics.hpp) is written against:
// K<T>(v) turns a generated coefficient into T. Any T with +, -, * and unary - works; a
// fixed-point type adds an overload of K for itself.
#pragma once

namespace exo::control::puma::abbrev {

template <class T>
constexpr T K(double v) {
  return T(v);
}

}  // namespace exo::control::puma::abbrev
