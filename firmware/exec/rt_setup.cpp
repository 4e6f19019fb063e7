#include "firmware/exec/rt_setup.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace exo::exec {
namespace {

void report(std::FILE* out, const char* step, int err, const char* hint) {
  std::fprintf(out, "real-time setup: %s failed: %s (%s)\n", step, std::strerror(err), hint);
}

// Touch the stack pages we will use so that the first deep call in a task does not page-fault.
__attribute__((noinline)) void prefault_stack(std::size_t bytes) {
  constexpr std::size_t kChunk = 4096;
  volatile unsigned char buf[kChunk];
  buf[0] = 0;
  if (bytes > kChunk) prefault_stack(bytes - kChunk);
  buf[kChunk - 1] = buf[0];
}

}  // namespace

int rt_setup(const RtOptions& opt, std::FILE* out) {
  int failed = 0;
  if (opt.lock_memory) {
    // MCL_CURRENT faults in and locks every page mapped now (text, data, bss: the static
    // control state); MCL_FUTURE keeps later mappings (stack growth) resident too.
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      report(out, "mlockall(MCL_CURRENT | MCL_FUTURE)", errno,
             "needs CAP_IPC_LOCK or a memlock limit of 'unlimited' (LimitMEMLOCK=infinity in the unit)");
      ++failed;
    }
  }
  prefault_stack(opt.stack_prefault_bytes);

  sched_param sp{};
  sp.sched_priority = opt.priority;
  const int lo = sched_get_priority_min(SCHED_FIFO), hi = sched_get_priority_max(SCHED_FIFO);
  if (opt.priority < lo || opt.priority > hi) {
    std::fprintf(out, "real-time setup: SCHED_FIFO priority %d failed: out of range %d..%d\n", opt.priority, lo, hi);
    ++failed;
  } else if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
    report(out, "sched_setscheduler(SCHED_FIFO)", errno,
           "needs CAP_SYS_NICE or an rtprio limit (LimitRTPRIO in the unit, or /etc/security/limits.d)");
    ++failed;
  }

  if (opt.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (opt.cpu >= CPU_SETSIZE) {
      std::fprintf(out, "real-time setup: CPU affinity %d failed: no such CPU\n", opt.cpu);
      ++failed;
    } else {
      CPU_SET(opt.cpu, &set);
      if (sched_setaffinity(0, sizeof(set), &set) != 0) {
        report(out, "sched_setaffinity", errno, "the CPU does not exist or is not allowed for this process");
        ++failed;
      }
    }
  }
  return failed;
}

}  // namespace exo::exec
