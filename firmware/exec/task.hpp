// One entry of the constexpr task table. Ctx is the application object the tasks act on;
// the executive never looks inside it.
#pragma once
#include <cstdint>

namespace exo::exec {

template <class Ctx>
struct Task {
  const char* name;
  void (*fn)(Ctx&);
  std::uint16_t period_ticks;  // 1, 3, 10, 100, ...
  std::uint16_t phase_ticks;   // runs when tick % period == phase
  std::uint32_t budget_us;     // execution-time budget; exceeding it is counted

  constexpr bool due(std::uint64_t tick) const { return tick % period_ticks == phase_ticks; }
};

// Compile-time checks of a table: periods positive, phases inside their period.
template <class Ctx, std::size_t N>
constexpr bool table_is_valid(const Task<Ctx> (&t)[N]) {
  for (std::size_t i = 0; i < N; ++i) {
    if (t[i].fn == nullptr || t[i].period_ticks == 0 || t[i].phase_ticks >= t[i].period_ticks) return false;
  }
  return true;
}

}  // namespace exo::exec
