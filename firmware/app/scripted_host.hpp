// A host emulated inside the image, for a board that scripts one (the sim's scenario [host],
// Platform::scripted_host_ms): a transport that delivers the host's CiA 301 heartbeat
// (operational) every period of the link task's clock and takes whatever the node sends. It
// stands in for --link when none is given, so that the host-heartbeat watchdog guards a host that
// has spoken in a run without one (fault_link_silence: the carrier drops, the watchdog latches).
#pragma once
#include <cstdint>

#include "firmware/link/transport.hpp"

namespace exo::app {

class ScriptedHost final : public link::Transport {
 public:
  void start(std::uint32_t period_ms, std::uint8_t host_node) {
    period_ns_ = static_cast<std::uint64_t>(period_ms) * 1'000'000u;
    node_ = host_node;
    next_ns_ = 0;
  }
  bool active() const { return period_ns_ != 0; }
  // The link task's time for this tick (before LinkTask::run).
  void set_now(std::uint64_t now_ns) { now_ns_ = now_ns; }

  link::Rx receive() override {
    link::Rx rx;
    if (period_ns_ == 0 || now_ns_ < next_ns_) return rx;
    next_ns_ = now_ns_ + period_ns_;
    rx.kind = link::Rx::Kind::kFrame;
    rx.frame = link::encode(link::Heartbeat{link::NmtState::kOperational}, node_);
    counters_.rx_frames.inc();
    return rx;
  }
  Status send(const link::CanFrame&) override {
    counters_.tx_frames.inc();
    return Status::kOk;
  }
  void flush() override {}
  bool ready() const override { return period_ns_ != 0; }
  int fd() const override { return -1; }
  void close() override { period_ns_ = 0; }

 private:
  std::uint64_t period_ns_ = 0, next_ns_ = 0, now_ns_ = 0;
  std::uint8_t node_ = 127;
};

}  // namespace exo::app
