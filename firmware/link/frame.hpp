// One classic CAN frame, as every transport (SocketCAN, SLCAN over a serial line or a pty)
// carries it, plus little-endian helpers for payloads. Shared by the firmware and host_tools.
#pragma once
#include <array>
#include <cstdint>

namespace exo::link {

inline constexpr std::uint32_t kMaxStdId = 0x7FF;
inline constexpr std::uint32_t kMaxExtId = 0x1FFFFFFF;

struct CanFrame {
  std::uint32_t id = 0;      // 11-bit, or 29-bit when extended
  std::uint8_t len = 0;      // 0..8 (classic CAN only)
  bool extended = false;
  bool remote = false;
  std::array<std::uint8_t, 8> data{};

  constexpr bool valid() const { return len <= 8 && id <= (extended ? kMaxExtId : kMaxStdId); }
};

constexpr CanFrame make_frame(std::uint32_t id, std::uint8_t len) {
  CanFrame f;
  f.id = id;
  f.len = len;
  return f;
}

// Little-endian payload access; offsets are the caller's responsibility (payloads are fixed).
constexpr void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFFu);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
constexpr void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFu);
}
constexpr std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
constexpr std::uint32_t get_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
constexpr void put_i16(std::uint8_t* p, std::int16_t v) { put_u16(p, static_cast<std::uint16_t>(v)); }
constexpr void put_i32(std::uint8_t* p, std::int32_t v) { put_u32(p, static_cast<std::uint32_t>(v)); }
constexpr std::int16_t get_i16(const std::uint8_t* p) { return static_cast<std::int16_t>(get_u16(p)); }
constexpr std::int32_t get_i32(const std::uint8_t* p) { return static_cast<std::int32_t>(get_u32(p)); }

}  // namespace exo::link
