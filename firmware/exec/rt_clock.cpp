#include "firmware/exec/rt_clock.hpp"

#include <cerrno>
#include <ctime>

namespace exo::exec {

std::uint64_t RtClock::now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ull + static_cast<std::uint64_t>(ts.tv_nsec);
}

void RtClock::sleep_until_ns(std::uint64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000ull);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000ull);
  // EINTR: a signal (e.g. SIGINT to stop) woke us; the executive re-checks its stop flag.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (now_ns() >= t_ns) break;
  }
}

}  // namespace exo::exec
