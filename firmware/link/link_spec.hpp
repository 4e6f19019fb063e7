// The --link argument shared by the image and hapticctl:
//   can:IFACE | serial:DEVICE[@BAUD] | pty        followed by options ",node=N,host=N,tdiv=N"
// node: this node's id (1..127, default 1); host: the host's heartbeat node id (default 127);
// tdiv: telemetry divider in ticks (0 = off; default per transport, protocol.hpp).
#pragma once
#include <cstddef>
#include <cstdint>

namespace exo::link {

struct LinkSpec {
  enum class Kind : std::uint8_t { kNone, kCan, kSerial, kPty };
  Kind kind = Kind::kNone;
  char path[96] = {};          // interface name or device path
  std::uint32_t baud = 115200; // serial only
  std::uint8_t node = 1;
  std::uint8_t host = 127;
  int telemetry_divider = -1;  // -1: the transport's default
};

// Returns false and writes a reason into err on a malformed spec.
bool parse_link_spec(const char* s, LinkSpec& out, char* err, std::size_t err_cap);
// The default telemetry divider for a spec (tdiv if given).
std::uint16_t telemetry_divider_for(const LinkSpec& s);

}  // namespace exo::link
