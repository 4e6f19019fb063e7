// SocketCAN transport: CAN_RAW, non-blocking, kernel filters for this node's ids, error frames
// (bus-off, error passive, controller overrun, restarted). While the controller is bus-off,
// send() refuses frames; the recovery (CAN_ERR_RESTARTED) is reported as a kBusOff event so
// the link can send EMCY 0x8140. Tests adopt one end of a socketpair(AF_UNIX, SOCK_SEQPACKET)
// carrying struct can_frame; filters are then applied in user space.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/link/transport.hpp"

struct can_frame;  // <linux/can.h>, included by the .cpp only

namespace exo::link {

struct CanFilter {
  std::uint32_t id;
  std::uint32_t mask;
};

class SocketCanTransport final : public Transport {
 public:
  static constexpr std::size_t kMaxFilters = 4;
  static constexpr std::size_t kTxQueue = 32;

  // Opens and binds a CAN_RAW socket on ifname. kUnsupported when the kernel has no CAN
  // (EAFNOSUPPORT), kBadArgument for an unknown interface.
  Status open(const char* ifname, const CanFilter* filters, std::size_t n_filters);
  // Takes over a connected socket that carries struct can_frame (tests); filters emulated.
  Status adopt(int fd, const CanFilter* filters, std::size_t n_filters);

  Rx receive() override;
  Status send(const CanFrame& f) override;
  void flush() override;
  bool ready() const override { return fd_ >= 0 && !bus_off_; }
  int fd() const override { return fd_; }
  void close() override;
  bool bus_off() const { return bus_off_; }

 private:
  bool accepts(std::uint32_t id) const;
  Rx receive_one(bool& more);
  Rx error_frame(const ::can_frame& k);  // bus-off, restart, controller state
  bool write_one(const CanFrame& f);  // false: would block (kept queued)

  int fd_ = -1;
  bool emulate_filters_ = false;
  bool bus_off_ = false;
  CanFilter filters_[kMaxFilters] = {};
  std::size_t n_filters_ = 0;
  CanFrame txq_[kTxQueue] = {};
  std::size_t tx_head_ = 0, tx_count_ = 0;
};

}  // namespace exo::link
