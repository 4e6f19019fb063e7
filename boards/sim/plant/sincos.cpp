// sin_cos2's constants as vectors (sincos.hpp), constant-initialised (usable from any static
// initialiser).
#include "boards/sim/plant/sincos.hpp"

#include <utility>

namespace exo::sim {

namespace {
template <int... I>
constexpr std::array<D2, sizeof...(I)> vectors(std::integer_sequence<int, I...>) {
  return {D2{sincos_detail::kValue[I], sincos_detail::kValue[I]}...};
}
}  // namespace

constinit const std::array<D2, sincos_detail::kCount> kSinCosVec = vectors(std::make_integer_sequence<int, sincos_detail::kCount>{});

}  // namespace exo::sim
