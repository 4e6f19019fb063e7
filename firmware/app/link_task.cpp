// The link task's tick and its transport (the frame handlers: link_frames.cpp; the object
// dictionary's values: link_od.cpp).
#include "firmware/app/link_task.hpp"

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

void LinkTask::apply_spec() {
  sdo_.set_node(spec_.node);
  od_.set_node(spec_.node);
  link::CommParams p;
  p.host = spec_.host;
  nmt_.configure(spec_.node, p);
  restore_app_params();
  configured_ = true;
}

bool LinkTask::configure(const char* spec, std::FILE* err) {
  configured_ = false;
  if (!spec) return true;
  char why[128];
  if (!link::parse_link_spec(spec, spec_, why, sizeof why)) {
    std::fprintf(err, "exohaptics: --link %s: %s\n", spec, why);
    return false;
  }
  apply_spec();
  return true;
}

bool LinkTask::open(std::FILE* out, std::FILE* err) {
  if (!configured_) return true;  // no link requested
  Status st = Status::kOk;
  switch (spec_.kind) {
    case link::LinkSpec::Kind::kPty: {
      char path[96];
      st = slcan_.open_pty(path, sizeof path);
      if (st == Status::kOk) {
        std::fprintf(out, "exohaptics: link pty %s (node %u, SLCAN)\n", path, spec_.node);
        std::fflush(out);
        t_ = &slcan_;
      }
      break;
    }
    case link::LinkSpec::Kind::kSerial:
      st = slcan_.open_serial(spec_.path, spec_.baud);
      if (st == Status::kOk) t_ = &slcan_;
      break;
    case link::LinkSpec::Kind::kCan: {
      // This node's ids (any function code), NMT, and the host's heartbeat.
      const link::CanFilter f[3] = {{0x000, 0x7FF}, {spec_.node, 0x07F},
                                    {link::cob_id(Function::kHeartbeat, spec_.host), 0x7FF}};
      st = can_.open(spec_.path, f, 3);
      if (st == Status::kOk) t_ = &can_;
      break;
    }
    case link::LinkSpec::Kind::kNone: return true;
  }
  if (st != Status::kOk) {
    std::fprintf(err, "exohaptics: link %s: %s%s\n", spec_.path[0] ? spec_.path : "pty", to_string(st),
                 st == Status::kUnsupported ? " (this kernel has no SocketCAN: EAFNOSUPPORT)" : "");
    return false;
  }
  return true;
}

void LinkTask::attach(link::Transport& t, const link::LinkSpec& spec) {
  spec_ = spec;
  apply_spec();
  t_ = &t;
}

void LinkTask::close() {
  if (!t_) return;
  if (t_->ready()) {
    send(link::encode(link::Heartbeat{NmtState::kStopped}, spec_.node));
    t_->flush();
  }
  t_->close();
  t_ = nullptr;
}

void LinkTask::send(const CanFrame& f) {
  if (!t_ || !t_->ready()) return;  // nobody is listening (SLCAN closed, bus-off): not an error
  if (!carrier_up_) {
    count(LinkCounter::kCarrierLostFrames);
    return;
  }
  (void)t_->send(f);  // a full queue is counted by the transport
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

void LinkTask::account_tick(const exec::TickInfo& tick) {
  if (ticks_seen_ > 0 && tick.slot > last_slot_ + 1) missed_ += tick.slot - last_slot_ - 1;
  last_slot_ = tick.slot;
  ++ticks_seen_;
  const std::uint64_t lat = tick.wake_ns > tick.deadline_ns ? tick.wake_ns - tick.deadline_ns : 0;
  wake_sum_ns_ += lat;
  if (lat > wake_max_ns_) wake_max_ns_ = lat;
}

void LinkTask::receive_frames() {
  std::uint32_t n = 0;
  const std::uint64_t start = clock_();
  for (; n < kMaxFramesPerTick; ++n) {
    if (n > 0 && clock_() - start > kRxBudgetNs) {  // the rest waits for the next tick
      count(LinkCounter::kTimeBudgetExhausted);
      break;
    }
    const link::Rx r = t_->receive();
    if (r.kind == link::Rx::Kind::kNone) break;
    if (!carrier_up_) {  // the line is down: this never reached us
      if (r.kind == link::Rx::Kind::kFrame) count(LinkCounter::kCarrierLostFrames);
      continue;
    }
    check_ready();  // a command on this line may have opened the SLCAN channel
    if (r.kind == link::Rx::Kind::kFrame) {
      count(LinkCounter::kRxFrames);
      handle_frame(r.frame);
    } else if (r.kind == link::Rx::Kind::kEvent) {
      handle_rx_event(r.event);
    } else if (r.kind == link::Rx::Kind::kError) {
      count(LinkCounter::kIoErrors);
      break;  // a failing descriptor: try again next tick
    }
  }
  if (n == kMaxFramesPerTick) count(LinkCounter::kBudgetExhausted);
  if (n > max_frames_in_tick_) max_frames_in_tick_ = n;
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
    sup_->latch(Fault::kHeartbeatLost);  // EMCY 0x8130 follows from report_faults()
  }
  if (stream_.went_stale(now_ns_, stale_ms_)) {
    count(LinkCounter::kStaleStreams);
    send_event(LinkEvent::kStaleStream, stream_.last_seq());
    if (port_.surface_stale) port_.surface_stale(port_.ctx);
  }
}

void LinkTask::run(Supervisor& sup, const TelemetrySample& tel, const exec::TickInfo& tick, std::uint64_t now_ns,
                   bool carrier_up) {
  carrier_up_ = carrier_up;
  sup_ = &sup;
  tel_ = &tel;
  tick_ = tick;
  now_ns_ = now_ns;
  account_tick(tick);
  if (!t_) return;
  check_ready();
  refill_answer_budgets();
  receive_frames();
  check_ready();
  run_timers();
  report_faults();
  if (nmt_.heartbeat_due(now_ns)) send(nmt_.heartbeat(now_ns));
  send_status();
  if (nmt_.state() == NmtState::kOperational && tdiv_ > 0 && tick.slot % tdiv_ == 0) send_telemetry();
  t_->flush();
  mirror_transport_counters();
}

void LinkTask::send_status() {
  link::NodeStatus s;
  s.supervisor_state = static_cast<std::uint8_t>(sup_->state());
  s.nmt_state = static_cast<std::uint8_t>(nmt_.state());
  s.fault_bits = static_cast<std::uint16_t>(sup_->faults().bits & 0xFFFFu);
  s.first_cause = sup_->first_cause() == Fault::kCount ? 0xFF : static_cast<std::uint8_t>(sup_->first_cause());
  s.scene_generation = static_cast<std::uint8_t>(scene_.generation() & 0xFFu);
  const std::uint32_t e = link_errors();
  s.link_errors = static_cast<std::uint16_t>(e > 0xFFFFu ? 0xFFFFu : e);
  if (status_.due(s, nmt_.state() == NmtState::kOperational, now_ns_)) send(link::encode(s, spec_.node));
}

void LinkTask::send_telemetry() {
  link::TelemetryFrames t;
  t.tick = static_cast<std::uint32_t>(tel_->tick & 0xFFFFFFFFu);
  t.finger_pos_m = tel_->finger_pos_m;
  t.surface_pos_m = tel_->surface_pos_m;
  t.finger_vel_mps = tel_->finger_vel_mps;
  t.force_cmd_n = tel_->force_cmd_n;
  t.force_act_n = tel_->force_act_n;
  t.coil_current_act_a = tel_->coil_current_act_a;
  t.coil_current_cmd_a = tel_->coil_current_cmd_a;
  t.passivity_energy_j = tel_->passivity_energy_j;
  t.passivity_damping_nspm = tel_->passivity_damping_nspm;
  t.surface_seq = tel_->surface_seq;  // the sample the surface was rendered from, not the newest
  t.supervisor_state = static_cast<std::uint8_t>(sup_->state());
  t.nmt_state = static_cast<std::uint8_t>(nmt_.state());
  t.fault_bits = static_cast<std::uint16_t>(sup_->faults().bits & 0xFFFFu);
  CanFrame fr[link::kTelemetryFrameCount];
  link::encode(t, spec_.node, fr);
  for (const CanFrame& f : fr) send(f);
}

}  // namespace exo::app
