// Technology 80 Model 5312B quadrature encoder card: ASSUMED register map.
// No public register map of the 5312B was found. It is modelled as one LS7166-class 24-bit
// quadrature counter per channel, laid out as on other ISA LS7166 cards (LinuxCNC's hal_tiro
// and hal_stg drivers): a data port at base + 2*ch and a control port at base + 2*ch + 1.
// The LS7166 command bytes (register select in bits 7:6) follow the LSI/CSI LS7166 data sheet
// as used by those drivers. Everything card-specific (channel count, stride) lives here so that
// the real map changes one place. See docs/hardware/tech80_5312b.md.
#pragma once
#include <cstdint>

namespace exo::drivers::tech80_5312b {

inline constexpr unsigned kChannels = 2;          // [A] the two exoskeleton drive motors
inline constexpr std::uint16_t kChannelStride = 2; // [A]
inline constexpr std::uint16_t kExtent = kChannels * kChannelStride;
inline constexpr unsigned kCounterBits = 24;

// Per-channel registers (8 bit), relative to base + ch * kChannelStride.
enum class Reg : std::uint8_t {
  kData = 0x00,     // R: output latch, byte by byte through the address pointer; W: preset
  kControl = 0x01,  // W: command byte (MCR/ICR/OCCR/QR); R: output status register (OSR)
};
constexpr std::uint16_t data_offset(unsigned ch) {
  return static_cast<std::uint16_t>(ch * kChannelStride + static_cast<unsigned>(Reg::kData));
}
constexpr std::uint16_t control_offset(unsigned ch) {
  return static_cast<std::uint16_t>(ch * kChannelStride + static_cast<unsigned>(Reg::kControl));
}

// Register select (bits 7:6 of a control write).
enum class Select : std::uint8_t {
  kMcr = 0x00,   // master control
  kIcr = 0x40,   // input control
  kOccr = 0x80,  // output/counter control
  kQr = 0xC0,    // quadrature
};

// Master control register bits.
enum class Mcr : std::uint8_t {
  kResetAddress = 0x01,     // reset the byte address pointer (next data access is byte 0)
  kLatchCounter = 0x02,     // transfer the counter to the output latch
  kResetCounter = 0x04,
  kPresetToCounter = 0x08,
  kResetBorrowCarry = 0x10,
  kMasterReset = 0x20,
};

// Input control register bits.
enum class Icr : std::uint8_t {
  kSwapAB = 0x01,    // reverses the count direction
  kEnableAB = 0x08,  // enable the A/B inputs
};

// Output/counter control: binary count, normal (non-divide, non-cycle) mode is all zeros.
enum class Occr : std::uint8_t { kBinaryNormal = 0x00 };

// Quadrature register: multiplier.
enum class Qr : std::uint8_t { kX1 = 0x01, kX2 = 0x02, kX4 = 0x03 };

// Output status register bits (control port read).
enum class Osr : std::uint8_t {
  kBorrow = 0x01,
  kCarry = 0x02,
  kCompare = 0x04,
  kSign = 0x08,
  kUp = 0x10,
};

// Probe [A]: with the inputs still disabled after the master reset, a pattern written to the
// preset register (3 bytes, LSB first), moved to the counter and latched must read back from the
// output latch byte for byte (the LS7166 data sheet's PR -> CNTR -> OL path). No byte of it is
// 0xFF, what an empty slot reads. The card has no documented ID register.
inline constexpr std::uint32_t kProbePattern = 0x5AA53C;

// The command bytes the driver writes, composed once.
inline constexpr std::uint8_t kCmdMasterReset = static_cast<std::uint8_t>(Select::kMcr) | static_cast<std::uint8_t>(Mcr::kMasterReset);
inline constexpr std::uint8_t kCmdInputAB = static_cast<std::uint8_t>(Select::kIcr) | static_cast<std::uint8_t>(Icr::kEnableAB);
inline constexpr std::uint8_t kCmdOutputBinary = static_cast<std::uint8_t>(Select::kOccr) | static_cast<std::uint8_t>(Occr::kBinaryNormal);
inline constexpr std::uint8_t kCmdQuadX4 = static_cast<std::uint8_t>(Select::kQr) | static_cast<std::uint8_t>(Qr::kX4);
inline constexpr std::uint8_t kCmdResetCounter = static_cast<std::uint8_t>(Select::kMcr) |
                                                 static_cast<std::uint8_t>(Mcr::kResetCounter) |
                                                 static_cast<std::uint8_t>(Mcr::kResetBorrowCarry) |
                                                 static_cast<std::uint8_t>(Mcr::kResetAddress);
inline constexpr std::uint8_t kCmdResetAddress = static_cast<std::uint8_t>(Select::kMcr) | static_cast<std::uint8_t>(Mcr::kResetAddress);
inline constexpr std::uint8_t kCmdPresetToCounter = static_cast<std::uint8_t>(Select::kMcr) | static_cast<std::uint8_t>(Mcr::kPresetToCounter);
inline constexpr std::uint8_t kCmdLatch = static_cast<std::uint8_t>(Select::kMcr) |
                                          static_cast<std::uint8_t>(Mcr::kResetAddress) |
                                          static_cast<std::uint8_t>(Mcr::kLatchCounter);

}  // namespace exo::drivers::tech80_5312b
