#include "firmware/link/nmt_slave.hpp"

namespace exo::link {

namespace {
constexpr std::uint64_t kMsNs = 1'000'000;
}

void NmtSlave::configure(std::uint8_t node, const CommParams& power_on) {
  node_ = node;
  power_on_ = p_ = power_on;
}

CanFrame NmtSlave::boot(std::uint64_t now_ns) {
  state_ = NmtState::kPreOperational;
  next_hb_ns_ = now_ns + static_cast<std::uint64_t>(p_.heartbeat_ms) * kMsNs;
  armed_ = false;
  return encode(Heartbeat{NmtState::kBootUp}, node_);
}

NmtSlave::Rx NmtSlave::decode_nmt(const CanFrame& f, NmtCommand& c) const {
  if (f.len != 2) return Rx::kBadLength;
  if (f.data[1] != 0 && f.data[1] != node_) return Rx::kNotOurs;
  c = static_cast<NmtCommand>(f.data[0]);
  switch (c) {
    case NmtCommand::kStart:
    case NmtCommand::kStop:
    case NmtCommand::kPreOperational:
    case NmtCommand::kResetNode:
    case NmtCommand::kResetCommunication: return Rx::kCommand;
  }
  return Rx::kUnknownCommand;
}

CanFrame NmtSlave::heartbeat(std::uint64_t now_ns) {
  next_hb_ns_ = now_ns + static_cast<std::uint64_t>(p_.heartbeat_ms) * kMsNs;
  return encode(Heartbeat{state_}, node_);
}

bool NmtSlave::on_host_heartbeat(const CanFrame& f, std::uint64_t now_ns) {
  Heartbeat h;
  if (!decode(f, h)) return false;
  if (h.nmt == NmtState::kStopped) {
    armed_ = false;  // the host said goodbye
  } else {
    armed_ = p_.host_timeout_ms > 0;
    last_host_ns_ = now_ns;
  }
  return true;
}

bool NmtSlave::host_lost(std::uint64_t now_ns) {
  if (!armed_ || now_ns - last_host_ns_ <= static_cast<std::uint64_t>(p_.host_timeout_ms) * kMsNs) return false;
  armed_ = false;
  return true;
}

std::uint32_t NmtSlave::set_host_heartbeat(std::uint32_t v) {
  const std::uint32_t host = (v >> 16) & 0xFFu, ms = v & 0xFFFFu;
  if (!valid_node_id(host) || host == node_) return sdo::abort_code::kRange;
  if (ms != 0 && ms < 20) return sdo::abort_code::kValueTooLow;
  p_.host = static_cast<std::uint8_t>(host);
  p_.host_timeout_ms = static_cast<std::uint16_t>(ms);
  if (ms == 0) armed_ = false;
  return 0;
}

}  // namespace exo::link
