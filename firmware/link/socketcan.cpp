#include "firmware/link/socketcan.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace exo::link {
namespace {

can_frame to_kernel(const CanFrame& f) {
  can_frame k{};
  k.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u) | (f.remote ? CAN_RTR_FLAG : 0u);
  k.can_dlc = f.len;
  std::memcpy(k.data, f.data.data(), 8);
  return k;
}

}  // namespace

Status SocketCanTransport::open(const char* ifname, const CanFilter* filters, std::size_t n_filters) {
  close();
  if (n_filters > kMaxFilters) return Status::kBadArgument;
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return (errno == EAFNOSUPPORT || errno == EPROTONOSUPPORT) ? Status::kUnsupported : Status::kIoError;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, ifname, IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
    ::close(fd);
    return Status::kBadArgument;
  }
  can_filter kf[kMaxFilters] = {};
  for (std::size_t i = 0; i < n_filters; ++i) {
    kf[i].can_id = filters[i].id;
    kf[i].can_mask = filters[i].mask | CAN_EFF_FLAG | CAN_RTR_FLAG;  // standard data frames only
  }
  // Bus-off, controller state (warning/passive/overrun), restarts and TX timeouts.
  const can_err_mask_t err_mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED;
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if ((n_filters > 0 && ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, kf, static_cast<socklen_t>(sizeof(can_filter) * n_filters)) != 0) ||
      ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0 ||
      ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return Status::kIoError;
  }
  fd_ = fd;
  emulate_filters_ = false;
  n_filters_ = n_filters;
  for (std::size_t i = 0; i < n_filters; ++i) filters_[i] = filters[i];
  return Status::kOk;
}

Status SocketCanTransport::adopt(int fd, const CanFilter* filters, std::size_t n_filters) {
  close();
  if (fd < 0 || n_filters > kMaxFilters) return Status::kBadArgument;
  const int fl = ::fcntl(fd, F_GETFL);
  if (fl < 0 || ::fcntl(fd, F_SETFL, fl | O_NONBLOCK) != 0) return Status::kBadArgument;
  fd_ = fd;
  emulate_filters_ = true;
  n_filters_ = n_filters;
  for (std::size_t i = 0; i < n_filters; ++i) filters_[i] = filters[i];
  return Status::kOk;
}

void SocketCanTransport::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  bus_off_ = false;
  tx_head_ = tx_count_ = 0;
}

bool SocketCanTransport::accepts(std::uint32_t id) const {
  if (n_filters_ == 0) return true;
  for (std::size_t i = 0; i < n_filters_; ++i) {
    if ((id & filters_[i].mask) == (filters_[i].id & filters_[i].mask)) return true;
  }
  return false;
}

Rx SocketCanTransport::receive() {
  Rx r;
  bool more = false;
  r = receive_one(more);
  // A datagram with nothing for the caller (a filtered id, a warning) is not "queue empty".
  if (r.kind == Rx::Kind::kNone && more) r.kind = Rx::Kind::kSkipped;
  return r;
}

Rx SocketCanTransport::error_frame(const can_frame& k) {
  Rx r;
  counters_.error_frames.inc();
  r.kind = Rx::Kind::kEvent;
  if (k.can_id & CAN_ERR_BUSOFF) {
    if (!bus_off_) counters_.bus_off.inc();
    bus_off_ = true;
    tx_count_ = 0;  // stale frames are not replayed after recovery
    r.kind = Rx::Kind::kNone;  // reported when the controller is back (RESTARTED)
    return r;
  }
  if (k.can_id & CAN_ERR_RESTARTED) {
    const bool was = bus_off_;
    bus_off_ = false;
    if (was) {
      r.event = LinkEvent::kBusOff;
      return r;
    }
    r.kind = Rx::Kind::kNone;
    return r;
  }
  if (k.can_id & CAN_ERR_CRTL) {
    if (k.data[1] & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) {
      counters_.rx_overruns.inc();
      r.event = LinkEvent::kRxOverrun;
      return r;
    }
    if (k.data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
      counters_.error_passive.inc();
      r.event = LinkEvent::kErrorPassive;
      return r;
    }
  }
  r.kind = Rx::Kind::kNone;  // warnings and TX timeouts: counted as error frames only
  return r;
}

Rx SocketCanTransport::receive_one(bool& more) {
  more = false;
  Rx r;
  can_frame k{};
  const ssize_t got = ::read(fd_, &k, sizeof k);
  if (got < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return r;
    counters_.read_errors.inc();
    r.kind = Rx::Kind::kError;
    r.status = Status::kIoError;
    return r;
  }
  if (got == 0) return r;
  more = true;
  if (static_cast<std::size_t>(got) != sizeof k) {  // a CAN FD frame or a truncated datagram
    counters_.read_errors.inc();
    r.kind = Rx::Kind::kEvent;
    r.event = LinkEvent::kBadLength;
    return r;
  }
  if (k.can_id & CAN_ERR_FLAG) return error_frame(k);
  CanFrame f;
  f.extended = (k.can_id & CAN_EFF_FLAG) != 0;
  f.remote = (k.can_id & CAN_RTR_FLAG) != 0;
  f.id = k.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  if (k.can_dlc > 8) {
    counters_.read_errors.inc();
    r.kind = Rx::Kind::kEvent;
    r.event = LinkEvent::kBadLength;
    return r;
  }
  f.len = k.can_dlc;
  std::memcpy(f.data.data(), k.data, 8);
  if (emulate_filters_ && (f.extended || f.remote || !accepts(f.id))) return r;
  counters_.rx_frames.inc();
  r.kind = Rx::Kind::kFrame;
  r.frame = f;
  return r;
}

bool SocketCanTransport::write_one(const CanFrame& f) {
  const can_frame k = to_kernel(f);
  const ssize_t w = ::write(fd_, &k, sizeof k);
  if (w == static_cast<ssize_t>(sizeof k)) {
    counters_.tx_frames.inc();
    return true;
  }
  if (w < 0 && (errno == ENOBUFS || errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return false;
  counters_.write_errors.inc();
  return true;  // a frame the socket refused for good: do not retry it forever
}

Status SocketCanTransport::send(const CanFrame& f) {
  if (fd_ < 0 || bus_off_) return Status::kNotReady;
  if (!f.valid()) {
    counters_.tx_dropped.inc();  // a frame no bus can carry is dropped, and counted like a full queue
    return Status::kBadArgument;
  }
  if (tx_count_ == kTxQueue) {
    counters_.tx_dropped.inc();
    return Status::kOverflow;
  }
  txq_[(tx_head_ + tx_count_) % kTxQueue] = f;
  ++tx_count_;
  return Status::kOk;
}

void SocketCanTransport::flush() {
  // Bounded by the queue length; stops at the first frame the socket cannot take now.
  while (tx_count_ > 0 && fd_ >= 0 && !bus_off_) {
    if (!write_one(txq_[tx_head_])) return;
    tx_head_ = (tx_head_ + 1) % kTxQueue;
    --tx_count_;
  }
}

}  // namespace exo::link
