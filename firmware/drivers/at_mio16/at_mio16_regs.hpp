// National Instruments AT-MIO-16 (original, not the -E series) register map.
// Source: Linux comedi driver comedi/drivers/ni_atmio16d.c (C. Baugher, 2000), which drives
// the AT-MIO-16 and AT-MIO-16D; register offsets, command/status bits, the polled single
// conversion and the gain table are taken from it. See docs/hardware/at_mio16.md.
#pragma once
#include <cstdint>

namespace exo::drivers::at_mio16 {

inline constexpr std::uint16_t kExtent = 0x20;  // ATMIO16D_SIZE: 32 bytes of I/O space
inline constexpr unsigned kChannels = 16;       // single-ended (8 differential)
inline constexpr unsigned kAdcBits = 12;
inline constexpr std::uint16_t kAdcMask = 0x0FFF;
inline constexpr std::int32_t kAdcHalfScale = 2048;  // counts at 0 V in offset binary

// All registers are 16 bit. Several offsets are shared between a write and a read register.
enum class Reg : std::uint16_t {
  kCommand1 = 0x00,      // W: command register 1
  kStatus = 0x00,        // R: status register
  kCommand2 = 0x02,      // W: command register 2
  kMuxCounter = 0x04,    // W: mux counter (scan sequencing; 0 for single conversions)
  kMuxGain = 0x06,       // W: mux/gain entry: channel, gain index, LASTONE
  kStartConvert = 0x08,  // W: strobe, any value starts one conversion
  kStartDaq = 0x0A,      // W: strobe, starts a timed acquisition (unused here)
  kAdClear = 0x0C,       // W: strobe, clears the A/D FIFO and its error flags
  kExtStrobe = 0x0E,     // W: external strobe output
  kDac0 = 0x10,          // W: analog output 0
  kDac1 = 0x12,          // W: analog output 1
  kInt2Clear = 0x14,     // W: strobe, clears interrupt 2
  kAdFifo = 0x16,        // R: A/D FIFO, 12-bit result
  kTimerData = 0x18,     // R/W: AM9513A data
  kTimerCommand = 0x1A,  // W: AM9513A command / R: status
  kDigital = 0x1C,       // R/W: MIO-16 digital in/out
};

// Command register 1 bits.
enum class Command1 : std::uint16_t {
  k2sCompAdc = 0x0001,  // "2SCADC". comedi names it two's complement but sets it for straight
                        // binary ("select straight binary mode"); which one holds is a board
                        // setting (rig.hpp), not a fact this header decides.
  k1632Cnt = 0x0002,
  kScanEn = 0x0008,
  kDaqEn = 0x0010,
  kDmaEn = 0x0020,
  kConvIntEn = 0x0080,
};

// Command register 2 bits.
enum class Command2 : std::uint16_t {
  kScn2 = 0x0010,
  kIntEn = 0x0080,
  kDoutEn0 = 0x0100,
  kDoutEn1 = 0x0200,
};

// Status register bits.
enum class StatusBit : std::uint16_t {
  kAdOverrun = 0x0100,   // a conversion started before the previous one finished
  kAdOverflow = 0x0200,  // the A/D FIFO overflowed
  kDaqProg = 0x0800,
  kConvAvail = 0x2000,   // a result is in the FIFO
  kDaqStopInt = 0x4000,
};
inline constexpr std::uint16_t kStatusErrorMask = 0x0300;  // kAdOverrun | kAdOverflow

// Probe: after the A/D clear of init (comedi: it empties the FIFO and clears the error flags)
// and before any conversion, the status can show neither data nor an error. An empty slot
// reads 0xFFFF, every one of these bits set. The card has no ID register (comedi probes none).
inline constexpr std::uint16_t kProbeClearMask = 0x2300;  // kConvAvail | kAdOverflow | kAdOverrun

// Mux/gain register fields.
enum class MuxGain : std::uint16_t {
  kChannelMask = 0x000F,  // bits 3:0
  kLastOne = 0x0010,      // last entry of a scan list
  kGainMask = 0x00C0,     // bits 7:6: gain index
};
inline constexpr unsigned kGainShift = 6;

// Gain index -> amplifier gain, bipolar +-10 V board setting (comedi range table
// range_atmio16d_ai_10_bipolar: +-10, +-1, +-0.1, +-0.02 V, i.e. gains 1, 10, 100, 500: the
// "L" variant; the "H" variant has 1, 2, 4, 8 and is not modelled).
inline constexpr unsigned kGainCount = 4;
inline constexpr std::uint16_t kGain[kGainCount] = {1, 10, 100, 500};
inline constexpr double kBipolarFullScaleV = 10.0;  // +-10 V at gain 1

// How the A/D FIFO presents a result.
enum class Coding : std::uint8_t {
  kStraightBinary,  // offset binary: 0 = -FS, 2048 = 0 V, 4095 = +FS - 1 LSB
  kTwosComplement,  // 12-bit two's complement: 0x800 = -FS, 0 = 0 V, 0x7FF = +FS - 1 LSB
};

// Bound on status polls for one conversion. The AT-MIO-16 converts in about 10-25 us; one ISA
// read costs ~1 us, so 64 polls are generous while still bounding a stuck converter.
inline constexpr unsigned kConvertPolls = 64;

}  // namespace exo::drivers::at_mio16
