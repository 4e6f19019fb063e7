// libFuzzer: the link task's receive path as the image runs it on a serial line: the input is the
// byte stream a host writes (SLCAN lines, junk, over-long lines), carried by a socket into the
// device-side SLCAN transport, and the link task runs tick by tick until it has read it all (NMT,
// heartbeats, SDO over the real object table, scene uploads, the surface stream). Invariants: no
// more than kMaxFramesPerTick frames in a tick; a scene reaches the haptics glue only after it
// validated; a streamed surface is finite; the link reports no fault but the heartbeat's.
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

#include "firmware/app/link_task.hpp"

using namespace exo;
using namespace exo::link;

namespace {
// Harness arithmetic, not code under test: no coverage feedback from it.
// The lines in the input bound the ticks it needs: kMaxFramesPerTick lines (or skipped reads) a
// tick, one read() of kRxChunk bytes each.
__attribute__((no_sanitize("coverage"))) std::size_t ticks_for(const std::uint8_t* data, std::size_t size) {
  std::size_t ends = 0;
  for (std::size_t i = 0; i < size; ++i) ends += data[i] == '\r' || data[i] == '\n' || data[i] == '\a';
  return ends / app::LinkTask::kMaxFramesPerTick + size / SlcanStreamTransport::kRxChunk + 4;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 8192) return 0;  // the socket's buffer takes it in one write
  static int sv[2] = {-1, -1};  // one socket pair for the whole run; each input starts a fresh task on it
  if (sv[0] < 0 && ::socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0) std::abort();
  const int fd = ::dup(sv[0]);  // the transport closes its descriptor
  if (fd < 0) std::abort();
  if (size > 0 && ::write(sv[1], data, size) != static_cast<ssize_t>(size)) std::abort();
  static app::LinkTask* lt = nullptr;
  static SlcanStreamTransport* t = nullptr;
  // Fresh state per input, without a heap allocation per input's worth of state in the loop.
  alignas(app::LinkTask) static unsigned char lt_mem[sizeof(app::LinkTask)];
  alignas(SlcanStreamTransport) static unsigned char t_mem[sizeof(SlcanStreamTransport)];
  t = new (t_mem) SlcanStreamTransport(SlcanStreamTransport::Role::kDevice);
  lt = new (lt_mem) app::LinkTask();
  if (t->adopt(fd) != Status::kOk) std::abort();
  LinkSpec spec;
  spec.kind = LinkSpec::Kind::kSerial;
  lt->attach(*t, spec);
  lt->set_clock([] { return std::uint64_t{0}; });  // the frame budget, not the machine's load, bounds a tick
  lt->bind(app::HapticsLinkPort{
      nullptr,
      [](void*, const control::Scene& s) {
        if (!control::validate(s).ok()) std::abort();
        return control::SceneError{};
      },
      [](void*, double pos, double vel, std::uint16_t, std::uint64_t) {
        if (!std::isfinite(pos) || !std::isfinite(vel)) std::abort();
      },
      [](void*) {}});
  app::Supervisor sup;
  sup.init_done();
  app::TelemetrySample tel{};
  exec::TickInfo tick{0, 0, 0};
  std::uint64_t now = 1'000'000'000'000ull;
  // Ticks until the task has read the whole input (a tick that stopped short of the frame budget
  // found its read buffer empty; the socket holds nothing more), then one more for the timers and
  // answers; ticks_for() bounds them in case it never does.
  const std::size_t ticks = ticks_for(data, size);
  bool consumed = false;
  for (std::size_t n = 0; n < ticks; ++n) {
    const std::uint32_t full = lt->counter(LinkCounter::kBudgetExhausted);
    lt->run(sup, tel, tick, now);
    ++tick.slot;
    tick.deadline_ns = tick.wake_ns = tick.slot * 1'000'000ull;
    now += 1'000'000;
    if (consumed) break;
    int waiting = 0;
    consumed = lt->counter(LinkCounter::kBudgetExhausted) == full && ::ioctl(sv[0], FIONREAD, &waiting) == 0 && waiting == 0;
  }
  if (lt->get(od::Var::kMaxFramesSeen, 0) > app::LinkTask::kMaxFramesPerTick) std::abort();
  FaultSet others = sup.faults();
  others.bits &= ~(1u << static_cast<unsigned>(Fault::kHeartbeatLost));
  if (others.any()) std::abort();
  lt->close();
  lt->~LinkTask();
  t->~SlcanStreamTransport();
  // What the task did not read and what it answered: gone before the next input.
  char sink[4096];
  for (int s : sv)
    while (::recv(s, sink, sizeof sink, MSG_DONTWAIT) > 0) {
    }
  return 0;
}
