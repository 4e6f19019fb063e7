// Time source of the executive. Two implementations live in firmware/exec:
// the real-time clock (CLOCK_MONOTONIC) and the virtual clock for lockstep runs.
#pragma once
#include <cstdint>

namespace exo {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::uint64_t now_ns() = 0;
  // Block until the absolute time t_ns (no-op if it has passed).
  virtual void sleep_until_ns(std::uint64_t t_ns) = 0;
};

}  // namespace exo
