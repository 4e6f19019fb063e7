#include "firmware/link/slcan.hpp"

#include <cstdio>

namespace exo::link::slcan {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool parse_hex(const char* p, std::size_t digits, std::uint32_t& out) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < digits; ++i) {
    const int h = hex_value(p[i]);
    if (h < 0) return false;
    v = (v << 4) | static_cast<std::uint32_t>(h);
  }
  out = v;
  return true;
}

void put_hex(char* p, std::uint32_t v, std::size_t digits) {
  for (std::size_t i = 0; i < digits; ++i) p[digits - 1 - i] = kHex[(v >> (4 * i)) & 0xFu];
}

}  // namespace

std::size_t format_frame(const CanFrame& f, char* out, std::size_t cap, int timestamp_ms) {
  if (!f.valid() || cap < kMaxLine + 1) return 0;
  std::size_t n = 0;
  const std::size_t id_digits = f.extended ? 8 : 3;
  out[n++] = f.remote ? (f.extended ? 'R' : 'r') : (f.extended ? 'T' : 't');
  put_hex(out + n, f.id, id_digits);
  n += id_digits;
  out[n++] = static_cast<char>('0' + f.len);
  if (!f.remote) {
    for (std::size_t i = 0; i < f.len; ++i) {
      put_hex(out + n, f.data[i], 2);
      n += 2;
    }
  }
  if (timestamp_ms >= 0) {
    put_hex(out + n, static_cast<std::uint32_t>(timestamp_ms % 60000), 4);
    n += 4;
  }
  out[n++] = kCr;
  return n;
}

bool parse_frame(const char* line, std::size_t n, CanFrame& f) {
  if (n < 1) return false;
  const char k = line[0];
  const bool ext = (k == 'T' || k == 'R');
  const bool rtr = (k == 'r' || k == 'R');
  if (!(k == 't' || k == 'T' || k == 'r' || k == 'R')) return false;
  const std::size_t id_digits = ext ? 8 : 3;
  if (n < 1 + id_digits + 1) return false;
  std::uint32_t id = 0;
  if (!parse_hex(line + 1, id_digits, id)) return false;
  if (id > (ext ? kMaxExtId : kMaxStdId)) return false;
  const char d = line[1 + id_digits];
  if (d < '0' || d > '8') return false;
  const std::uint8_t len = static_cast<std::uint8_t>(d - '0');
  const std::size_t head = 2 + id_digits;
  const std::size_t body = rtr ? 0 : 2u * len;
  // Exactly the data, or the data and a 4-digit timestamp.
  if (n != head + body && n != head + body + 4) return false;
  CanFrame out;
  out.id = id;
  out.len = len;
  out.extended = ext;
  out.remote = rtr;
  for (std::size_t i = 0; i < body / 2; ++i) {
    std::uint32_t b = 0;
    if (!parse_hex(line + head + 2 * i, 2, b)) return false;
    out.data[i] = static_cast<std::uint8_t>(b);
  }
  if (n == head + body + 4) {
    std::uint32_t ts = 0;
    if (!parse_hex(line + head + body, 4, ts)) return false;
  }
  f = out;
  return true;
}

LineAssembler::Event LineAssembler::push(char c) {
  if (c == kCr || c == '\n' || c == kBel) {
    const bool was_overlong = overlong_;
    const std::size_t len = pending_;
    pending_ = 0;
    overlong_ = false;
    if (was_overlong) return Event::kOverlong;
    if (c == kBel) {
      n_ = 0;
      return Event::kBell;
    }
    if (len == 0) return Event::kNone;
    n_ = len;
    buf_[n_] = '\0';
    return Event::kLine;
  }
  if (overlong_) return Event::kNone;
  if (pending_ >= kMaxLine) {
    overlong_ = true;
    return Event::kNone;
  }
  buf_[pending_++] = c;
  return Event::kNone;
}

namespace {
constexpr const char* kOk = "\r";
constexpr const char* kErr = "\a";
Device::Outcome refused() {
  Device::Outcome o;
  o.reply = kErr;
  o.error = true;
  return o;
}
Device::Outcome ok(const char* reply = kOk) {
  Device::Outcome o;
  o.reply = reply;
  return o;
}
}  // namespace

Device::Outcome Device::handle_line(const char* line, std::size_t n) {
  if (n == 0) return Outcome{};  // nothing to answer
  const char c = line[0];
  if (c == 't' || c == 'T' || c == 'r' || c == 'R') return frame_line(line, n);
  return command_line(line, n);
}

Device::Outcome Device::frame_line(const char* line, std::size_t n) {
  Outcome o;
  if (!open_ || listen_only_) return refused();
  if (!parse_frame(line, n, o.f)) return refused();
  o.frame = true;
  o.reply = (line[0] == 't' || line[0] == 'r') ? "z\r" : "Z\r";
  return o;
}

Device::Outcome Device::command_line(const char* line, std::size_t n) {
  const char c = line[0];
  std::uint32_t v = 0;
  switch (c) {
    case 'S':
      if (n != 2 || line[1] < '0' || line[1] > '9') return refused();
      bitrate_index_ = line[1] - '0';
      return ok();
    case 's': return n == 5 && parse_hex(line + 1, 4, v) ? ok() : refused();
    case 'O':
    case 'L':
      if (n != 1) return refused();
      open_ = true;
      listen_only_ = (c == 'L');
      return ok();
    case 'C':
      if (n != 1) return refused();
      open_ = false;
      listen_only_ = false;
      return ok();
    case 'F':
      if (n != 1) return refused();
      std::snprintf(reply_, sizeof reply_, "F%02X\r", status_flags_);
      return ok(reply_);
    case 'V': return n == 1 ? ok("V1013\r") : refused();  // hardware 10, software 13: python-can reads two decimal pairs
    case 'v': return n == 1 ? ok("v1013\r") : refused();
    case 'N': return n == 1 ? ok("NEXO1\r") : refused();  // python-can takes the four characters after N
    case 'Z':
      if (n != 2 || (line[1] != '0' && line[1] != '1')) return refused();
      timestamps_ = line[1] == '1';
      return ok();
    case 'M':
    case 'm':  // acceptance filters are a controller matter; this device takes all
      return n == 9 && parse_hex(line + 1, 8, v) ? ok() : refused();
    case 'U': return n == 2 && line[1] >= '0' && line[1] <= '6' ? ok() : refused();
    default: return refused();
  }
}

}  // namespace exo::link::slcan
