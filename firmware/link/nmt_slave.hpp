// NMT slave and heartbeats (CiA 301): the node's NMT state, the heartbeat producer (0x1017,
// 1-byte frames, boot-up included) and the consumer of the host's heartbeat (0x1016 sub 1).
// What an NMT command does to the application is the caller's business (the link glue asks the
// supervisor); this class only decodes the command and keeps the communication state.
// Reset communication restores the communication parameters (0x1016, 0x1017) to their
// power-on values, as CiA 301 says and CANopenNode does (CO_NMT_Heartbeat.c); reset node also
// the application's, which the caller restores.
#pragma once
#include <cstdint>

#include "firmware/link/protocol.hpp"

namespace exo::link {

struct CommParams {
  std::uint16_t heartbeat_ms = kDefaultHeartbeatMs;
  std::uint8_t host = kDefaultHostNodeId;
  std::uint16_t host_timeout_ms = kDefaultHostHeartbeatTimeoutMs;
};

class NmtSlave {
 public:
  enum class Rx : std::uint8_t { kNotOurs, kBadLength, kUnknownCommand, kCommand };

  void configure(std::uint8_t node, const CommParams& power_on);
  std::uint8_t node() const { return node_; }
  NmtState state() const { return state_; }
  void set_state(NmtState s) { state_ = s; }

  // Boot-up (also after a reset): the boot-up heartbeat, then pre-operational; the host watch
  // ends until the host's next heartbeat.
  CanFrame boot(std::uint64_t now_ns);
  void restore_comm_params() { p_ = power_on_; if (p_.host_timeout_ms == 0) armed_ = false; }
  Rx decode_nmt(const CanFrame& f, NmtCommand& c) const;

  // Producer.
  bool heartbeat_due(std::uint64_t now_ns) const { return p_.heartbeat_ms > 0 && now_ns >= next_hb_ns_; }
  CanFrame heartbeat(std::uint64_t now_ns);
  void announce_now(std::uint64_t now_ns) { next_hb_ns_ = now_ns; }  // a host (re)opened the line

  // Consumer.
  bool is_host_heartbeat(const CanFrame& f) const { return f.id == cob_id(Function::kHeartbeat, p_.host); }
  bool on_host_heartbeat(const CanFrame& f, std::uint64_t now_ns);  // false: not 1 byte
  bool host_lost(std::uint64_t now_ns);  // true once, when the watch expires
  bool host_watch_armed() const { return armed_; }

  // Parameters (the object dictionary's 0x1016:1 and 0x1017; ranges checked by the table).
  const CommParams& params() const { return p_; }
  std::uint32_t host_heartbeat_value() const { return (static_cast<std::uint32_t>(p_.host) << 16) | p_.host_timeout_ms; }
  std::uint32_t set_host_heartbeat(std::uint32_t v);  // 0 or the abort code (0x06090030)
  void set_heartbeat_ms(std::uint16_t ms) { p_.heartbeat_ms = ms; }

 private:
  std::uint8_t node_ = kDefaultNodeId;
  CommParams power_on_{}, p_{};
  NmtState state_ = NmtState::kPreOperational;
  std::uint64_t next_hb_ns_ = 0, last_host_ns_ = 0;
  bool armed_ = false;
};

}  // namespace exo::link
