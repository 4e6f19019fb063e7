// SLCAN (LAWICEL ASCII CAN) codec: frame lines, a line assembler, and the device-side command
// interpreter. One line per command or frame, terminated by CR (LF accepted too). The device
// answers CR for OK and BEL for an error; V, v, N and F answer in the formats python-can and
// can-utils expect. Frames are emitted in upper-case hex; both cases are accepted.
// No heap, bounded work per byte; shared by the firmware and host_tools.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/link/frame.hpp"

namespace exo::link::slcan {

inline constexpr char kCr = '\r';
inline constexpr char kBel = '\a';
// Longest valid line without its terminator: 'T' + 8 id + 1 dlc + 16 data + 4 timestamp.
inline constexpr std::size_t kMaxLine = 30;
// Bytes on the wire for one frame line with its CR (no timestamp): 11-bit id.
constexpr std::size_t line_bytes(std::uint8_t len, bool extended = false) {
  return (extended ? 10u : 5u) + 2u * len + 1u;
}

// Writes the frame's line with its CR into out (cap >= kMaxLine + 1). timestamp_ms < 0: none,
// else 0..59999 as 4 hex digits (Z1). Returns the byte count, 0 if the frame is invalid.
std::size_t format_frame(const CanFrame& f, char* out, std::size_t cap, int timestamp_ms = -1);

// Parses one frame line (t/T/r/R, no terminator). Accepts an optional 4-hex-digit timestamp
// after the data. Returns false on any deviation (bad hex, DLC > 8, wrong length, id range).
bool parse_frame(const char* line, std::size_t n, CanFrame& f);

// Collects bytes into lines. Lines longer than kMaxLine are discarded up to their terminator
// and reported once as kOverlong.
class LineAssembler {
 public:
  enum class Event : std::uint8_t { kNone, kLine, kOverlong, kBell };
  // kLine: line()/size() hold the line (without terminator) until the next push.
  // Empty lines are not reported (lenient: some hosts send a bare CR).
  Event push(char c);
  const char* line() const { return buf_; }
  std::size_t size() const { return n_; }
  void reset() {
    n_ = 0;
    overlong_ = false;
  }

 private:
  char buf_[kMaxLine + 1] = {};
  std::size_t n_ = 0;
  std::size_t pending_ = 0;  // length of the line being assembled
  bool overlong_ = false;
};

// The device side of SLCAN: interprets a complete line.
class Device {
 public:
  struct Outcome {
    const char* reply = "";       // bytes to send back (CR, BEL, "V1013\r", ...)
    bool frame = false;           // the line carried a frame for the node
    bool error = false;           // answered BEL (malformed or refused)
    CanFrame f{};
  };
  Outcome handle_line(const char* line, std::size_t n);

  bool is_open() const { return open_; }
  bool listen_only() const { return listen_only_; }
  bool timestamps() const { return timestamps_; }
  int bitrate_index() const { return bitrate_index_; }
  // Status flags reported by F (LAWICEL bits: 3 data overrun, 5 error passive, 7 bus error).
  void set_status_flags(std::uint8_t f) { status_flags_ = f; }
  void close() { open_ = false; }

 private:
  // handle_line's two halves: frames (t, T, r, R) and the configuration and query commands.
  Outcome frame_line(const char* line, std::size_t n);
  Outcome command_line(const char* line, std::size_t n);
  bool open_ = false;
  bool listen_only_ = false;
  bool timestamps_ = false;
  int bitrate_index_ = 8;  // 1 Mbit/s, the LAWICEL S8
  std::uint8_t status_flags_ = 0;
  char reply_[8] = {};
};

}  // namespace exo::link::slcan
