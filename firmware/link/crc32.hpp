// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320, init and final xor 0xFFFFFFFF), the
// whole-scene check of the scene upload. crc32("123456789") == 0xCBF43926.
#pragma once
#include <cstddef>
#include <cstdint>

namespace exo::link {

std::uint32_t crc32(const std::uint8_t* p, std::size_t n, std::uint32_t crc = 0);

}  // namespace exo::link
