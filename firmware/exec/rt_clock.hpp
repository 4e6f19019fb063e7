// CLOCK_MONOTONIC with absolute-deadline sleeps (clock_nanosleep, TIMER_ABSTIME), so that
// the tick period does not drift with the time spent in the tasks.
#pragma once
#include <cstdint>

#include "firmware/core/clock.hpp"

namespace exo::exec {

class RtClock final : public Clock {
 public:
  std::uint64_t now_ns() override;
  void sleep_until_ns(std::uint64_t t_ns) override;
};

}  // namespace exo::exec
