#pragma once
// A memo's key: two values with the same object representation. A pure function given equal bits
// returns equal bits, so a memo keyed on them returns exactly what the function would; values that
// compare equal with other bits (0.0 and -0.0) or a NaN only cost a recomputation.
#include <cstddef>
#include <cstring>
#include <type_traits>

namespace exo {

inline bool same_bits(const double* a, const double* b, std::size_t n) {
  return std::memcmp(a, b, n * sizeof(double)) == 0;
}

template <class T>
  requires std::is_trivially_copyable_v<T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

}  // namespace exo
