// NI AT-AO-10 driver: the manual's reset sequence, ten 12-bit DACs (DAC0 through register
// group 2), both codings, volts to codes. Speaks codes and volts only.
#pragma once
#include <array>
#include <cstdint>

#include "firmware/core/status.hpp"
#include "firmware/drivers/at_ao10/at_ao10_regs.hpp"
#include "firmware/drivers/common/reg_table.hpp"
#include "firmware/ports/port_io.hpp"

namespace exo::drivers::at_ao10 {

struct Config {
  Coding coding = Coding::kBipolarTwosComplement;  // the card's jumpers
};

// Reset sequence (comedi atao_reset, "the reset sequence described in the manual").
// Then the probe (kProbeClearMask).
inline constexpr std::array<RegOp, 13> kResetTable{
    RegOp::out16(u16(Reg::kCfg1), 0),
    RegOp::out8(u16(Reg::kTimerCommand), u8(TimerWord::kCounter1Mode4)),
    RegOp::out8(u16(Reg::kTimerCounter1), u8(TimerWord::kCounter1Load)),
    RegOp::out8(u16(Reg::kTimerCommand), u8(TimerWord::kCounter2Mode4)),
    RegOp::out16(u16(Reg::kCfg2), 0),
    RegOp::out16(u16(Reg::kCfg3), 0),
    RegOp::in16(u16(Reg::kFifo)),  // reading 0x0C clears the DAC FIFO
    RegOp::out16(u16(Reg::kCfg1), u16(Cfg1::kGrp2Wr)),
    RegOp::out16(u16(Reg::kInt1Clear), 0),
    RegOp::out16(u16(Reg::kInt2Clear), 0),
    RegOp::out16(u16(Reg::kDmaTcClear), 0),
    RegOp::out16(u16(Reg::kCfg1), 0),
    RegOp::check16(u16(Reg::kStatus), kProbeClearMask, 0),
};
static_assert(table_fits(kResetTable, kExtent));

class AtAo10 {
 public:
  constexpr AtAo10(ports::Port base, Config cfg) : base_(base), cfg_(cfg) {}

  // Reset sequence and probe, then every DAC to 0 V (also when the probe failed: a card that
  // answers oddly still gets safe outputs). kNotPresent / kVerifyFailed leave it not ready.
  Status init(ports::PortIo& io);
  // Writes a code in the coding's range (bipolar -2048..2047, unipolar 0..4095).
  Status write_code(unsigned channel, std::int32_t code);
  // Volts -> code (rounded, clamped); a clamped value is written and reported kOutOfRange.
  Status write_volts(unsigned channel, double volts);
  // Every DAC to 0 V (the code for 0 V; unipolar: 0).
  Status write_all_zero();

  static constexpr std::int32_t min_code(Coding c) { return c == Coding::kBipolarTwosComplement ? kBipolarMinCode : 0; }
  static constexpr std::int32_t max_code(Coding c) {
    return c == Coding::kBipolarTwosComplement ? kBipolarMaxCode : kUnipolarMaxCode;
  }
  // Volts per LSB: 20 V / 4096 bipolar (4.883 mV), 10 V / 4096 unipolar (2.441 mV).
  static constexpr double volts_per_lsb(Coding c) {
    return (c == Coding::kBipolarTwosComplement ? 2.0 * kFullScaleV : kFullScaleV) / 4096.0;
  }
  static constexpr double code_to_volts(std::int32_t code, Coding c) { return static_cast<double>(code) * volts_per_lsb(c); }
  // Unclamped rounding; the caller clamps.
  static constexpr std::int32_t volts_to_code_unclamped(double v, Coding c) {
    const double x = v / volts_per_lsb(c);
    return static_cast<std::int32_t>(x >= 0 ? x + 0.5 : x - 0.5);
  }
  // The 16-bit word a code is written as: bipolar sign-extended two's complement.
  static constexpr std::uint16_t code_to_word(std::int32_t code, Coding c) {
    if (c == Coding::kBipolarTwosComplement) return static_cast<std::uint16_t>(static_cast<std::int16_t>(code));
    return static_cast<std::uint16_t>(code);
  }

  const DriverCounters& counters() const { return counters_; }
  std::int32_t last_code(unsigned channel) const { return channel < kChannels ? last_code_[channel] : 0; }
  std::uint32_t writes() const { return writes_; }
  Coding coding() const { return cfg_.coding; }
  bool ready() const { return io_ != nullptr; }
  const CheckFailure& probe() const { return probe_; }

 private:
  ports::Port port(std::uint16_t off) const { return static_cast<ports::Port>(base_ + off); }
  Status put_code(unsigned channel, std::int32_t code);  // write_code

  ports::Port base_;
  Config cfg_;
  CheckFailure probe_{};
  ports::PortIo* io_ = nullptr;
  std::uint16_t cfg1_ = 0;  // shadow of the write-only CFG1
  std::array<std::int32_t, kChannels> last_code_{};
  DriverCounters counters_{};
  std::uint32_t writes_ = 0;
};

}  // namespace exo::drivers::at_ao10
