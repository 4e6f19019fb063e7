// SLCAN over a byte stream: a serial device (termios raw, any baud rate), a pseudo-terminal the
// image creates (openpty; the path is printed), or an adopted file descriptor (tests).
// Device role (the firmware): interprets LAWICEL commands, answers CR/BEL, sends no frame
// before the host's `O`. Host role (hapticctl): sends `O` on open and `C` on close, parses the
// device's frame lines and ignores its CR/z/Z acknowledgements.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/link/slcan.hpp"
#include "firmware/link/transport.hpp"

namespace exo::link {

class SlcanStreamTransport final : public Transport {
 public:
  enum class Role : std::uint8_t { kDevice, kHost };
  static constexpr std::size_t kTxBuffer = 4096;
  static constexpr std::size_t kRxChunk = 256;  // bytes per read() call

  explicit SlcanStreamTransport(Role role = Role::kDevice) : role_(role) {}

  // Opens a serial device raw at baud (standard rates via cfsetspeed, others via termios2).
  Status open_serial(const char* path, std::uint32_t baud);
  // Creates a pseudo-terminal; its slave path is copied into path_out.
  Status open_pty(char* path_out, std::size_t cap);
  // Takes over an open descriptor (made non-blocking).
  Status adopt(int fd);

  Rx receive() override;
  Status send(const CanFrame& f) override;
  void flush() override;
  bool ready() const override { return fd_ >= 0 && (role_ == Role::kHost || dev_.is_open()); }
  int fd() const override { return fd_; }
  void close() override;

  // Bytes queued but not yet written.
  std::size_t tx_pending() const { return tx_count_; }
  // Host role: queue a raw command line (without CR), e.g. "O", "S8", "V". kOverflow: no room,
  // dropped and counted (tx_dropped).
  Status send_command(const char* cmd);
  void set_timestamp_source(std::uint32_t ms) { ts_ms_ = ms; }
  void set_status_flags(std::uint8_t f) { dev_.set_status_flags(f); }
  // Device role: the BEL answers to bad lines are rate-limited (a token bucket the caller
  // refills once per tick): a flood of junk costs at most `burst`, then `per_refill` per tick.
  void refill_error_replies(unsigned per_refill, unsigned burst) {
    bel_tokens_ = bel_tokens_ + per_refill > burst ? burst : bel_tokens_ + per_refill;
  }
  const slcan::Device& device() const { return dev_; }

 private:
  Status queue_bytes(const char* p, std::size_t n);  // all or nothing
  Rx process_line();
  void answer_bel();  // one BEL, if the rate limit allows

  Role role_;
  int fd_ = -1;
  int keep_fd_ = -1;  // pty slave kept open so the master never sees EIO between clients
  slcan::LineAssembler asm_{};
  slcan::Device dev_{};
  char rx_[kRxChunk] = {};
  std::size_t rx_len_ = 0, rx_pos_ = 0;
  char tx_[kTxBuffer] = {};
  std::size_t tx_head_ = 0, tx_count_ = 0;
  std::uint32_t ts_ms_ = 0;
  unsigned bel_tokens_ = kBelBurst;

 public:
  static constexpr unsigned kBelBurst = 256;  // a human's mistakes and a short burst: all answered
};

}  // namespace exo::link
