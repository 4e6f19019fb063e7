#include "firmware/link/crc32.hpp"

namespace exo::link {

// Bitwise: the scene is a few kB, uploaded rarely; a table would cost 1 kB of RAM for nothing.
std::uint32_t crc32(const std::uint8_t* p, std::size_t n, std::uint32_t crc) {
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

}  // namespace exo::link
