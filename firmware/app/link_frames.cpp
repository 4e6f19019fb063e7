// The link task's frame handlers: NMT (and what it does to the supervisor), the host
// heartbeat, the surface stream (RPDO1), SDO, and the transport's events.
#include "firmware/app/link_task.hpp"

namespace exo::app {

using link::CanFrame;
using link::Function;
using link::LinkCounter;
using link::LinkEvent;
using link::NmtCommand;
using link::NmtState;

namespace {
std::uint32_t id_and_len(const CanFrame& f) { return f.id | (static_cast<std::uint32_t>(f.len) << 16); }
}  // namespace

void LinkTask::handle_frame(const CanFrame& f) {
  if (f.extended || f.remote) {
    count(LinkCounter::kUnknownIds);
    if (!f.extended && link::node_of(f.id) == spec_.node) send_event(LinkEvent::kUnknownId, f.id);
    return;
  }
  if (f.id == static_cast<std::uint32_t>(Function::kNmt)) return handle_nmt(f);
  if (nmt_.is_host_heartbeat(f)) return handle_host_heartbeat(f);
  if (link::node_of(f.id) != spec_.node) {  // another node's traffic (SLCAN carries everything)
    count(LinkCounter::kUnknownIds);
    return;
  }
  const std::uint32_t fn = link::function_of(f.id);
  if (fn == static_cast<std::uint32_t>(Function::kRpdo1)) return handle_rpdo(f);
  if (fn == static_cast<std::uint32_t>(Function::kSdoRx)) return handle_sdo(f);
  if (sync_on_ && fn == static_cast<std::uint32_t>(Function::kRpdo2)) return handle_host_sync(f);
  count(LinkCounter::kUnknownIds);
  send_event(LinkEvent::kUnknownId, id_and_len(f));
}

void LinkTask::handle_nmt(const CanFrame& f) {
  NmtCommand c{};
  switch (nmt_.decode_nmt(f, c)) {
    case link::NmtSlave::Rx::kNotOurs: return;
    case link::NmtSlave::Rx::kBadLength:
      count(LinkCounter::kBadLengths);
      send_event(LinkEvent::kBadLength, id_and_len(f));
      return;
    case link::NmtSlave::Rx::kUnknownCommand:
      count(LinkCounter::kMalformedLines);  // an NMT command that does not exist
      send_event(LinkEvent::kMalformedLine, f.data[0]);
      return;
    case link::NmtSlave::Rx::kCommand: apply_nmt(c); return;
  }
}

void LinkTask::apply_nmt(NmtCommand c) {
  switch (c) {
    case NmtCommand::kStart:
      if (sup_->state() == SupervisorState::kActive || sup_->activate()) {
        nmt_.set_state(NmtState::kOperational);
      } else {
        count(LinkCounter::kNmtRefused);
        send_event(LinkEvent::kNmtRefused, static_cast<std::uint32_t>(sup_->state()));
      }
      return;
    case NmtCommand::kStop:
    case NmtCommand::kPreOperational:
      sup_->deactivate();
      nmt_.set_state(c == NmtCommand::kStop ? NmtState::kStopped : NmtState::kPreOperational);
      stream_.reset();
      return;
    case NmtCommand::kResetNode:
      // The application reset: leave SAFE_STOP (the explicit command the supervisor needs),
      // the application's parameters back to their power-on values, then as reset communication.
      sup_->deactivate();
      if (sup_->safe_stop()) sup_->clear_and_ready();
      restore_app_params();
      [[fallthrough]];
    case NmtCommand::kResetCommunication:
      sup_->deactivate();
      nmt_.restore_comm_params();  // 0x1016, 0x1017 to their power-on values
      enter_boot();
      return;
  }
}

void LinkTask::handle_host_sync(const CanFrame& f) {
  if (!link::decode_host_sync(f, sync_acked_)) {
    count(LinkCounter::kBadLengths);
    send_event(LinkEvent::kBadLength, id_and_len(f));
    return;
  }
  sync_hello_ = true;  // the first one, whatever its tick, says the host is there
}

void LinkTask::handle_host_heartbeat(const CanFrame& f) {
  // A goodbye (state stopped) ends the lockstep with the host: the image runs on alone.
  if (sync_on_ && f.len == 1 && f.data[0] == static_cast<std::uint8_t>(NmtState::kStopped)) sync_on_ = false;
  if (nmt_.on_host_heartbeat(f, now_ns_)) return;
  count(LinkCounter::kBadLengths);  // CiA 301: a heartbeat is 1 byte
  send_event(LinkEvent::kBadLength, id_and_len(f));
}

void LinkTask::handle_rpdo(const CanFrame& f) {
  if (nmt_.state() != NmtState::kOperational) {
    count(LinkCounter::kPdoNotOperational);
    return;
  }
  link::SurfaceSample s;
  std::int16_t jump = 1;
  switch (stream_.on_frame(f, now_ns_, s, jump)) {
    case link::SurfaceStream::Verdict::kBadLength:
      count(LinkCounter::kBadLengths);
      send_event(LinkEvent::kBadLength, id_and_len(f));
      return;
    case link::SurfaceStream::Verdict::kDropped:  // a repeated or older sample: never back in time
      count(LinkCounter::kSequenceGaps);
      send_event(LinkEvent::kSequenceGap, static_cast<std::uint16_t>(jump));
      return;
    case link::SurfaceStream::Verdict::kAppliedAfterGap:
      count(LinkCounter::kSequenceGaps);
      send_event(LinkEvent::kSequenceGap, static_cast<std::uint16_t>(jump));
      break;
    case link::SurfaceStream::Verdict::kApplied: break;
  }
  surface_pos_m_ = s.pos_m;
  surface_seq_ = s.seq;
  if (port_.set_surface) port_.set_surface(port_.ctx, s.pos_m, s.vel_mps, s.seq, tick_.deadline_ns);
}

void LinkTask::handle_sdo(const CanFrame& f) {
  if (f.len != 8) count(LinkCounter::kBadLengths);  // the server answers with an abort
  CanFrame resp;
  if (!sdo_.handle(f, now_ns_, od_, resp)) return;
  if (resp.data[0] == link::sdo::kCsAbort) {
    count(LinkCounter::kSdoAborts);
    if (sdo_abort_tokens_ == 0) {  // a flood of bad requests: not every one is answered
      sdo_aborts_suppressed_.inc();
      return;
    }
    --sdo_abort_tokens_;
  }
  send(resp);
}

void LinkTask::handle_rx_event(LinkEvent e) {
  switch (e) {
    case LinkEvent::kMalformedLine: count(LinkCounter::kMalformedLines); return;  // answered BEL
    case LinkEvent::kBadLength: count(LinkCounter::kBadLengths); break;
    case LinkEvent::kBusOff: count(LinkCounter::kBusOff); break;
    case LinkEvent::kErrorPassive: count(LinkCounter::kErrorPassive); break;
    case LinkEvent::kRxOverrun: count(LinkCounter::kRxOverruns); break;
    default: break;
  }
  send_event(e, 0);
}

}  // namespace exo::app
