// The link task's tick: receiving within its budgets, the timers, EMCY and heartbeat (the
// transport's setup: link_transport.cpp; the frame handlers: link_frames.cpp; the TPDOs:
// link_tpdo.cpp; the object dictionary's values: link_od.cpp).
#include "firmware/app/link_task.hpp"

#include <poll.h>
#include <time.h>

namespace exo::app {

using link::CanFrame;
using link::Function;
using link::LinkCounter;
using link::LinkEvent;
using link::NmtState;

std::uint64_t LinkTask::wall_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000u + static_cast<std::uint64_t>(ts.tv_nsec);
}

void LinkTask::send(const CanFrame& f) {
  if (!t_ || !t_->ready()) return;  // nobody is listening (SLCAN closed, bus-off): not an error
  if (!carrier_up_) {
    count(LinkCounter::kCarrierLostFrames);
    return;
  }
  (void)t_->send(f);  // ready was checked; a full queue or an invalid frame is counted (tx_dropped)
}

void LinkTask::send_event(LinkEvent e, std::uint32_t detail) {
  // Every event is counted by the caller; the reporter rate-limits the EMCYs per kind.
  CanFrame f;
  const std::uint8_t state = sup_ ? static_cast<std::uint8_t>(sup_->state()) : 0;
  if (emcy_.on_event(e, detail, sup_ ? sup_->faults().bits : 0, state, now_ns_, spec_.node, f)) send(f);
}

void LinkTask::enter_boot() {
  send(nmt_.boot(now_ns_));  // CiA 301 boot-up: a 1-byte heartbeat of 0x00
  stream_.reset();
  status_.reset();
  sdo_.reset();
}

void LinkTask::check_ready() {
  const bool ready = t_->ready();
  if (ready && !was_ready_) {
    if (!booted_) {
      booted_ = true;
      enter_boot();  // the first time the channel carries frames: CiA 301 boot-up
    } else {
      nmt_.announce_now(now_ns_);  // a host (re)opened the channel: tell it our state at once
    }
  }
  was_ready_ = ready;
}

void LinkTask::report_faults() {
  // While the line is down nothing is reported (and nothing marked reported): the EMCYs of the
  // faults latched meanwhile go out when it returns.
  if (!sup_ || !carrier_up_) return;
  const Fault first = sup_->first_cause();
  CanFrame out[static_cast<unsigned>(Fault::kCount) + 1];
  const unsigned n = emcy_.on_faults(sup_->faults().bits, first == Fault::kCount ? 0xFF : static_cast<std::uint8_t>(first),
                                     static_cast<std::uint8_t>(sup_->state()), spec_.node, out, std::size(out));
  for (unsigned i = 0; i < n; ++i) send(out[i]);
}

bool LinkTask::receive_one() {
  const link::Rx r = t_->receive();
  if (r.kind == link::Rx::Kind::kNone) return false;
  if (!carrier_up_) {  // the line is down: this never reached us
    if (r.kind == link::Rx::Kind::kFrame) count(LinkCounter::kCarrierLostFrames);
    return true;
  }
  check_ready();  // a command on this line may have opened the SLCAN channel
  if (r.kind == link::Rx::Kind::kFrame) {
    count(LinkCounter::kRxFrames);
    handle_frame(r.frame);
  } else if (r.kind == link::Rx::Kind::kEvent) {
    handle_rx_event(r.event);
  } else if (r.kind == link::Rx::Kind::kError) {
    count(LinkCounter::kIoErrors);
    return false;  // a failing descriptor: try again next tick
  }
  return true;
}

void LinkTask::receive_frames() {
  std::uint32_t n = 0;
  const std::uint64_t start = clock_();
  for (; n < kMaxFramesPerTick; ++n) {
    if (n > 0 && clock_() - start > kRxBudgetNs) {  // the rest waits for the next tick
      count(LinkCounter::kTimeBudgetExhausted);
      break;
    }
    if (!receive_one()) break;
  }
  if (n == kMaxFramesPerTick) count(LinkCounter::kBudgetExhausted);
  if (n > max_frames_in_tick_) max_frames_in_tick_ = n;
}

bool LinkTask::host_sync_pending() const {
  if (!sync_on_) return false;
  if (!sync_hello_) return true;
  return sync_sent_ && static_cast<std::int32_t>(sync_acked_ - sync_tick_) < 0;
}

bool LinkTask::await_host_sync(std::uint64_t timeout_ns, std::FILE* err) {
  if (!t_ || !sup_) return true;  // before the first tick the handlers have no context yet
  const std::uint64_t start = wall_now_ns();
  while (host_sync_pending()) {
    now_ns_ = wall_now_ns();  // the handlers' host timers run on the wall clock
    if (receive_one()) continue;
    t_->flush();  // answers to what was handled (SLCAN replies, SDO)
    if (wall_now_ns() - start > timeout_ns) {
      if (!sync_hello_)
        std::fprintf(err, "exohaptics: --lockstep-host: no sync frame (0x%03x) from the host within %.0f s of the start\n",
                     link::cob_id(Function::kRpdo2, spec_.node), static_cast<double>(timeout_ns) * 1e-9);
      else
        std::fprintf(err, "exohaptics: --lockstep-host: the host did not acknowledge the telemetry of tick %u within %.0f s "
                          "(last acknowledged: %u)\n",
                     sync_tick_, static_cast<double>(timeout_ns) * 1e-9, sync_acked_);
      return false;
    }
    pollfd p{t_->fd(), POLLIN, 0};
    (void)::poll(&p, 1, 1);  // between ticks, bounded: the clock's wait, never a task's
  }
  t_->flush();
  return true;
}

void LinkTask::refill_answer_budgets() {
  if (sdo_abort_tokens_ < kSdoAbortBurst) ++sdo_abort_tokens_;
  if (t_ == &slcan_) slcan_.refill_error_replies(1, link::SlcanStreamTransport::kBelBurst);
}

void LinkTask::mirror_transport_counters() {
  // The transport counts what it dropped, sent or did not answer; mirror it.
  const link::TransportCounters& tc = t_->counters();
  counters_[static_cast<unsigned>(LinkCounter::kTxDropped)].n = tc.tx_dropped;
  counters_[static_cast<unsigned>(LinkCounter::kTxFrames)].n = tc.tx_frames;
  const std::uint32_t s = tc.replies_suppressed, a = sdo_aborts_suppressed_;
  counters_[static_cast<unsigned>(LinkCounter::kAnswersSuppressed)].n = s > UINT32_MAX - a ? UINT32_MAX : s + a;
}

void LinkTask::run_timers() {
  CanFrame resp;
  if (sdo_.poll(now_ns_, resp)) {
    count(LinkCounter::kSdoTimeouts);
    count(LinkCounter::kSdoAborts);
    send(resp);
  }
  if (nmt_.host_lost(now_ns_)) {
    count(LinkCounter::kHeartbeatLost);
    sup_->report(Fault::kHeartbeatLost);  // EMCY 0x8130 follows from report_faults()
  }
  if (stream_.went_stale(now_ns_, stale_ms_)) {
    count(LinkCounter::kStaleStreams);
    send_event(LinkEvent::kStaleStream, stream_.last_seq());
    if (port_.surface_stale) port_.surface_stale(port_.ctx);
  }
}

void LinkTask::run_transport(const TelemetrySample& tel, const exec::TickInfo& tick, std::uint64_t now_ns) {
  check_ready();
  refill_answer_budgets();
  receive_frames();
  check_ready();
  run_timers();
  report_faults();
  if (nmt_.heartbeat_due(now_ns)) send(nmt_.heartbeat(now_ns));
  send_status();
  if (nmt_.state() == NmtState::kOperational && tdiv_ > 0 && tick.slot % tdiv_ == 0) {
    send_telemetry();
    if (sync_on_ && sync_hello_ && t_->ready()) {  // --lockstep-host: the clock waits for its acknowledgement
      sync_tick_ = static_cast<std::uint32_t>(tel.tick & 0xFFFFFFFFu);
      sync_sent_ = true;
    }
  }
  t_->flush();
  mirror_transport_counters();
}

}  // namespace exo::app
