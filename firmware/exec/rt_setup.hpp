// Start-up steps that make the process real-time: memory locked, stack prefaulted,
// SCHED_FIFO at a priority, optional CPU affinity. Each failure is reported in plain words.
#pragma once
#include <cstddef>
#include <cstdio>

namespace exo::exec {

struct RtOptions {
  int priority = 80;   // SCHED_FIFO 1..99
  int cpu = -1;        // -1: no affinity
  bool lock_memory = true;
  std::size_t stack_prefault_bytes = 256 * 1024;
};

// Runs every step, reporting each failure to `out`. Returns the number of failed steps.
int rt_setup(const RtOptions& opt, std::FILE* out);

}  // namespace exo::exec
