// Lockstep time: it advances only when the executive sleeps (to the next tick) or when a test
// advances it. A 10 s run takes as long as the CPU needs.
#pragma once
#include <cstdint>

#include "firmware/core/clock.hpp"

namespace exo::exec {

class VirtualClock final : public Clock {
 public:
  std::uint64_t now_ns() override { return now_; }
  void sleep_until_ns(std::uint64_t t_ns) override {
    if (t_ns > now_) now_ = t_ns;
  }
  void advance_ns(std::uint64_t dt) { now_ += dt; }

 private:
  std::uint64_t now_ = 0;
};

}  // namespace exo::exec
