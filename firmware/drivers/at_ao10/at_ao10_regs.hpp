// National Instruments AT-AO-6/10 register map.
// Sources: Linux comedi driver comedi/drivers/ni_at_ao.c (D. Schleef), which cites NI's
// register-level document 320379 for the reset sequence and register groups; see
// docs/hardware/at_ao10.md.
#pragma once
#include <cstdint>

namespace exo::drivers::at_ao10 {

inline constexpr std::uint16_t kExtent = 0x20;  // ATAO_SIZE
inline constexpr unsigned kChannels = 10;
inline constexpr unsigned kDacBits = 12;

// 16-bit registers unless noted. Offsets marked "group 2" are reached only while CFG1.GRP2WR
// is set; the others are group 1.
enum class Reg : std::uint16_t {
  kDigitalIn = 0x00,     // R
  kDigitalOut = 0x00,    // W (group 1)
  kDmaTcClear = 0x00,    // W (group 2): clear DMA terminal count
  kCfg2 = 0x02,          // W (group 1): calibration DAC serial load, LDAC bits
  kInt1Clear = 0x02,     // W (group 2)
  kCfg3 = 0x04,          // W (group 1)
  kInt2Clear = 0x04,     // W (group 2)
  kTimerCounter1 = 0x06, // R/W 8 bit: 82C53 counter 1
  kTimerCounter2 = 0x07, // R/W 8 bit
  kTimerCounter3 = 0x08, // R/W 8 bit
  kTimerCommand = 0x09,  // W 8 bit: 82C53 control word
  kCfg1 = 0x0A,          // W
  kStatus = 0x0A,        // R
  kFifo = 0x0C,          // W (group 1): DAC FIFO; R: reading clears the FIFO
  kDac0 = 0x0C,          // W (group 2): DAC 0 shares 0x0C with the FIFO, hence GRP2WR
};

// DAC n is written at 0x0C + 2n (ATAO_DACn). n = 0 needs GRP2WR set (see Reg::kDac0).
constexpr std::uint16_t dac_offset(unsigned n) { return static_cast<std::uint16_t>(0x0C + 2 * n); }

// CFG1 bits.
enum class Cfg1 : std::uint16_t {
  kChannelMask = 0x000F,
  kDmaEn = 0x0010,
  kDmaRq = 0x0020,
  kExtUpdEn = 0x0040,
  kGrp2Wr = 0x0080,  // selects register group 2 for writes
  kFifoEn = 0x0100,
  kCnt2Src = 0x0200,
  kCnt1Src = 0x0400,
  kTcIntEn = 0x0800,
  kCntInt1En = 0x1000,
  kCntInt2En = 0x2000,
  kExtInt1En = 0x4000,
  kExtInt2En = 0x8000,
};

// Status register bits.
enum class StatusBit : std::uint16_t {
  kPromOut = 0x0001,
  kTcInt = 0x0002,
  kInt1 = 0x0004,
  kInt2 = 0x0008,
  kFifoFull = 0x0010,   // FF (active as in the manual; comedi does not use it)
  kFifoEmpty = 0x0020,  // FE
  kFifoHalf = 0x0040,   // FH
};

// Probe: the reset sequence clears the DMA terminal-count flag (group 2, DMA TC clear) and DMA
// stays off (CFG1 = 0), so the status cannot show TCINT afterwards; an empty slot reads 0xFFFF.
// That the flag reads 0 with DMA off is our reading of comedi's register list [A]. The card has
// no ID register (comedi probes none).
inline constexpr std::uint16_t kProbeClearMask = 0x0002;  // StatusBit::kTcInt

// 82C53 control words of the reset sequence: counter 1 then counter 2 into mode 4
// (software-triggered strobe), LSB-only access, with counter 1 loaded with 3.
enum class TimerWord : std::uint8_t {
  kCounter1Mode4 = 0x18,  // RWSEL0 | MODESEL2
  kCounter1Load = 0x03,
  kCounter2Mode4 = 0x58,  // CNTRSEL0 | RWSEL0 | MODESEL2
};

// DAC coding, set by jumpers on the card (comedi option [3]).
enum class Coding : std::uint8_t {
  kBipolarTwosComplement,  // +-10 V, 12-bit two's complement written sign-extended to 16 bits
  kUnipolarStraight,       // 0..10 V, straight binary 0..4095
};
inline constexpr double kFullScaleV = 10.0;
inline constexpr std::int32_t kBipolarMinCode = -2048;
inline constexpr std::int32_t kBipolarMaxCode = 2047;
inline constexpr std::int32_t kUnipolarMaxCode = 4095;

}  // namespace exo::drivers::at_ao10
