#include "firmware/link/link_spec.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "firmware/link/protocol.hpp"

namespace exo::link {
namespace {

bool parse_uint(const char* s, std::size_t n, unsigned long lo, unsigned long hi, unsigned long& out) {
  if (n == 0 || n > 10) return false;
  unsigned long v = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
    v = v * 10 + static_cast<unsigned long>(s[i] - '0');
  }
  if (v < lo || v > hi) return false;
  out = v;
  return true;
}

bool copy_path(const char* s, std::size_t n, LinkSpec& out) {
  if (n == 0 || n >= sizeof out.path) return false;
  std::memcpy(out.path, s, n);
  out.path[n] = '\0';
  return true;
}

}  // namespace

bool parse_link_spec(const char* s, LinkSpec& out, char* err, std::size_t err_cap) {
  auto fail = [&](const char* why) {
    if (err && err_cap) std::snprintf(err, err_cap, "%s", why);
    return false;
  };
  if (!s || !*s) return fail("empty link spec (use can:IFACE, serial:DEVICE[@BAUD] or pty)");
  LinkSpec r;
  const char* comma = std::strchr(s, ',');
  const std::size_t head = comma ? static_cast<std::size_t>(comma - s) : std::strlen(s);
  if (head == 3 && std::strncmp(s, "pty", 3) == 0) {
    r.kind = LinkSpec::Kind::kPty;
  } else if (head > 4 && std::strncmp(s, "can:", 4) == 0) {
    r.kind = LinkSpec::Kind::kCan;
    if (!copy_path(s + 4, head - 4, r) || head - 4 >= 16) return fail("can: needs an interface name (at most 15 characters)");
  } else if (head > 7 && std::strncmp(s, "serial:", 7) == 0) {
    r.kind = LinkSpec::Kind::kSerial;
    const char* dev = s + 7;
    const char* at = static_cast<const char*>(std::memchr(dev, '@', head - 7));
    const std::size_t dev_len = at ? static_cast<std::size_t>(at - dev) : head - 7;
    if (!copy_path(dev, dev_len, r)) return fail("serial: needs a device path");
    if (at) {
      unsigned long b = 0;
      if (!parse_uint(at + 1, static_cast<std::size_t>(s + head - (at + 1)), 50, 12000000, b))
        return fail("serial: baud rate must be an integer 50..12000000");
      r.baud = static_cast<std::uint32_t>(b);
    }
  } else {
    return fail("link spec must start with can:IFACE, serial:DEVICE[@BAUD] or pty");
  }
  // Options.
  const char* p = comma;
  while (p && *p == ',') {
    const char* key = p + 1;
    const char* next = std::strchr(key, ',');
    const std::size_t len = next ? static_cast<std::size_t>(next - key) : std::strlen(key);
    const char* eq = static_cast<const char*>(std::memchr(key, '=', len));
    if (!eq) return fail("link option must be key=value (node=, host=, tdiv=)");
    const std::size_t klen = static_cast<std::size_t>(eq - key);
    const char* val = eq + 1;
    const std::size_t vlen = len - klen - 1;
    unsigned long v = 0;
    if (klen == 4 && std::strncmp(key, "node", 4) == 0) {
      if (!parse_uint(val, vlen, 1, 127, v)) return fail("node= must be 1..127");
      r.node = static_cast<std::uint8_t>(v);
    } else if (klen == 4 && std::strncmp(key, "host", 4) == 0) {
      if (!parse_uint(val, vlen, 1, 127, v)) return fail("host= must be 1..127");
      r.host = static_cast<std::uint8_t>(v);
    } else if (klen == 4 && std::strncmp(key, "tdiv", 4) == 0) {
      if (!parse_uint(val, vlen, 0, 60000, v)) return fail("tdiv= must be 0..60000 ticks (0 = off)");
      r.telemetry_divider = static_cast<int>(v);
    } else {
      return fail("unknown link option (node=, host=, tdiv=)");
    }
    p = next;
  }
  if (r.node == r.host) return fail("node= and host= must differ");
  out = r;
  return true;
}

std::uint16_t telemetry_divider_for(const LinkSpec& s) {
  if (s.telemetry_divider >= 0) return static_cast<std::uint16_t>(s.telemetry_divider);
  return s.kind == LinkSpec::Kind::kCan ? kDefaultTelemetryDividerCan : kDefaultTelemetryDividerSerial;
}

}  // namespace exo::link
