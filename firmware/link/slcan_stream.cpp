#include "firmware/link/slcan_stream.hpp"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace exo::link {
namespace detail {
bool set_any_baud(int fd, std::uint32_t baud);
}

namespace {

bool set_nonblocking(int fd) {
  const int fl = ::fcntl(fd, F_GETFL);
  return fl >= 0 && ::fcntl(fd, F_SETFL, fl | O_NONBLOCK) == 0;
}

bool make_raw(int fd) {
  termios t{};
  if (::tcgetattr(fd, &t) != 0) return false;
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  return ::tcsetattr(fd, TCSANOW, &t) == 0;
}

speed_t standard_speed(std::uint32_t baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    default: return 0;
  }
}

}  // namespace

Status SlcanStreamTransport::open_serial(const char* path, std::uint32_t baud) {
  close();
  const int fd = ::open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return errno == EACCES || errno == EPERM ? Status::kNoPermission : Status::kIoError;
  if (!make_raw(fd)) {
    ::close(fd);
    return Status::kIoError;
  }
  if (baud != 0) {
    const speed_t sp = standard_speed(baud);
    bool ok = false;
    if (sp != 0) {
      termios t{};
      ok = ::tcgetattr(fd, &t) == 0 && ::cfsetspeed(&t, sp) == 0 && ::tcsetattr(fd, TCSANOW, &t) == 0;
    } else {
      ok = detail::set_any_baud(fd, baud);
    }
    // A pty accepts any speed setting; a real UART that refuses the rate is an error.
    if (!ok && ::isatty(fd)) {
      ::close(fd);
      return Status::kBadArgument;
    }
  }
  ::tcflush(fd, TCIOFLUSH);  // nothing stale from before we opened
  fd_ = fd;
  return Status::kOk;
}

Status SlcanStreamTransport::open_pty(char* path_out, std::size_t cap) {
  close();
  int master = -1, slave = -1;
  char name[128] = {};
  if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) return Status::kIoError;
  // Raw on the slave: otherwise the line discipline echoes what we write back to us.
  if (!make_raw(slave) || !set_nonblocking(master)) {
    ::close(master);
    ::close(slave);
    return Status::kIoError;
  }
  ::fcntl(master, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave, F_SETFD, FD_CLOEXEC);
  if (path_out && cap > 0) {
    std::strncpy(path_out, name, cap - 1);
    path_out[cap - 1] = '\0';
  }
  fd_ = master;
  keep_fd_ = slave;
  return Status::kOk;
}

Status SlcanStreamTransport::adopt(int fd) {
  close();
  if (fd < 0 || !set_nonblocking(fd)) return Status::kBadArgument;
  fd_ = fd;
  return Status::kOk;
}

void SlcanStreamTransport::close() {
  if (fd_ >= 0) {
    if (role_ == Role::kHost) {
      // Best effort on the way out: a full queue drops the command and counts it (send_command).
      (void)send_command("C");
      flush();
    }
    ::close(fd_);
  }
  if (keep_fd_ >= 0) ::close(keep_fd_);
  fd_ = keep_fd_ = -1;
  tx_head_ = tx_count_ = 0;
  rx_len_ = rx_pos_ = 0;
  asm_.reset();
  dev_.close();
}

Status SlcanStreamTransport::queue_bytes(const char* p, std::size_t n) {
  if (n > kTxBuffer - tx_count_) return Status::kOverflow;
  for (std::size_t i = 0; i < n; ++i) tx_[(tx_head_ + tx_count_ + i) % kTxBuffer] = p[i];
  tx_count_ += n;
  return Status::kOk;
}

Status SlcanStreamTransport::send_command(const char* cmd) {
  char line[slcan::kMaxLine + 2];
  std::size_t n = 0;
  while (cmd[n] && n < slcan::kMaxLine) {
    line[n] = cmd[n];
    ++n;
  }
  line[n++] = slcan::kCr;
  const Status st = queue_bytes(line, n);
  if (st != Status::kOk) counters_.tx_dropped.inc();
  return st;
}

Status SlcanStreamTransport::send(const CanFrame& f) {
  if (fd_ < 0) return Status::kNotReady;
  if (!ready()) return Status::kNotReady;  // device side: no frames before the host's O
  char line[slcan::kMaxLine + 1];
  const int ts = (role_ == Role::kDevice && dev_.timestamps()) ? static_cast<int>(ts_ms_ % 60000u) : -1;
  const std::size_t n = slcan::format_frame(f, line, sizeof line, ts);
  if (n == 0) {
    counters_.tx_dropped.inc();  // a frame SLCAN cannot spell is dropped, and counted like a full queue
    return Status::kBadArgument;
  }
  if (queue_bytes(line, n) != Status::kOk) {
    counters_.tx_dropped.inc();
    return Status::kOverflow;
  }
  counters_.tx_frames.inc();
  return Status::kOk;
}

void SlcanStreamTransport::flush() {
  // At most two write() calls (the ring may wrap); whatever the device cannot take waits.
  for (int k = 0; k < 2 && tx_count_ > 0 && fd_ >= 0; ++k) {
    const std::size_t chunk = tx_head_ + tx_count_ <= kTxBuffer ? tx_count_ : kTxBuffer - tx_head_;
    const ssize_t w = ::write(fd_, tx_ + tx_head_, chunk);
    if (w < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) counters_.write_errors.inc();
      return;
    }
    counters_.tx_bytes.add(static_cast<std::uint32_t>(w));
    tx_head_ = (tx_head_ + static_cast<std::size_t>(w)) % kTxBuffer;
    tx_count_ -= static_cast<std::size_t>(w);
    if (static_cast<std::size_t>(w) < chunk) return;
  }
}

void SlcanStreamTransport::answer_bel() {
  if (bel_tokens_ == 0) {
    counters_.replies_suppressed.inc();
    return;
  }
  --bel_tokens_;
  if (queue_bytes("\a", 1) != Status::kOk) counters_.tx_dropped.inc();
}

Rx SlcanStreamTransport::process_line() {
  Rx r;
  const char* line = asm_.line();
  const std::size_t n = asm_.size();
  if (role_ == Role::kHost) {
    CanFrame f;
    if (line[0] == 'z' || line[0] == 'Z') return r;  // acknowledgements of our frames
    if (line[0] == 'V' || line[0] == 'v' || line[0] == 'N' || line[0] == 'F') return r;
    if (slcan::parse_frame(line, n, f)) {
      counters_.rx_frames.inc();
      r.kind = Rx::Kind::kFrame;
      r.frame = f;
      return r;
    }
    counters_.malformed_lines.inc();
    r.kind = Rx::Kind::kEvent;
    r.event = LinkEvent::kMalformedLine;
    return r;
  }
  const slcan::Device::Outcome o = dev_.handle_line(line, n);
  if (o.error) answer_bel();
  else if (o.reply[0] != '\0' && queue_bytes(o.reply, std::strlen(o.reply)) != Status::kOk) counters_.tx_dropped.inc();
  if (o.frame) {
    counters_.rx_frames.inc();
    r.kind = Rx::Kind::kFrame;
    r.frame = o.f;
  } else if (o.error) {
    counters_.malformed_lines.inc();
    r.kind = Rx::Kind::kEvent;
    r.event = LinkEvent::kMalformedLine;
  }
  return r;
}

Rx SlcanStreamTransport::receive() {
  Rx r;
  if (fd_ < 0) return r;
  // Bounded: at most one read() and at most kRxChunk bytes examined per call.
  if (rx_pos_ >= rx_len_) {
    rx_pos_ = rx_len_ = 0;
    const ssize_t got = ::read(fd_, rx_, sizeof rx_);
    if (got < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return r;
      // EIO on a pty master: no client has the slave open (cannot happen while keep_fd_ is open).
      counters_.read_errors.inc();
      r.kind = Rx::Kind::kError;
      r.status = Status::kIoError;
      return r;
    }
    if (got == 0) return r;
    rx_len_ = static_cast<std::size_t>(got);
    counters_.rx_bytes.add(static_cast<std::uint32_t>(got));
  }
  while (rx_pos_ < rx_len_) {
    const slcan::LineAssembler::Event e = asm_.push(rx_[rx_pos_++]);
    if (e == slcan::LineAssembler::Event::kLine) {
      Rx out = process_line();
      if (out.kind != Rx::Kind::kNone) return out;
    } else if (e == slcan::LineAssembler::Event::kOverlong) {
      counters_.overlong_lines.inc();
      counters_.malformed_lines.inc();
      if (role_ == Role::kDevice) answer_bel();
      r.kind = Rx::Kind::kEvent;
      r.event = LinkEvent::kMalformedLine;
      return r;
    } else if (e == slcan::LineAssembler::Event::kBell) {
      counters_.bell_replies.inc();
      if (role_ == Role::kDevice) {
        counters_.malformed_lines.inc();
        r.kind = Rx::Kind::kEvent;
        r.event = LinkEvent::kMalformedLine;
        return r;
      }
    }
  }
  return r;
}

}  // namespace exo::link
