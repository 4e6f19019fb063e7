// Every coefficient finite: what Eigen's allFinite() returns (it tests x - x for a NaN), inline
// and without a branch per coefficient. GCC -O2 kept allFinite() as a call per vector, its
// expression built on the caller's stack and read back (a store-forwarding wait), then a branch
// per coefficient.
#pragma once
#include <utility>

#include <Eigen/Core>

namespace exo::control {

namespace detail {
template <class Derived, Eigen::Index... I>
[[gnu::always_inline]] inline bool all_finite(const Derived& x, std::integer_sequence<Eigen::Index, I...>) {
  // x_i - x_i is +0 for a finite x_i and NaN for an infinite or NaN one: the sum is +0 exactly
  // when all are finite.
  return (... + (x.coeff(I) - x.coeff(I))) == 0.0;
}
}  // namespace detail

// For fixed-size vectors and matrices (and their fixed-size blocks).
template <class Derived>
[[gnu::always_inline]] inline bool all_finite(const Eigen::MatrixBase<Derived>& x) {
  static_assert(Derived::SizeAtCompileTime != Eigen::Dynamic, "all_finite: fixed sizes only");
  return detail::all_finite(x.derived(), std::make_integer_sequence<Eigen::Index, Derived::SizeAtCompileTime>{});
}

}  // namespace exo::control
