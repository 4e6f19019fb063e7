// NI AT-MIO-16 driver: polled single conversions (mux/gain, start, bounded poll for
// conversion-available, error flags, FIFO read), both FIFO codings, counts to volts.
// Speaks counts and volts only; what a volt means (PSD metres, coil amperes) is the board's.
#pragma once
#include <array>
#include <cstdint>

#include "firmware/core/status.hpp"
#include "firmware/drivers/at_mio16/at_mio16_regs.hpp"
#include "firmware/drivers/common/reg_table.hpp"
#include "firmware/ports/port_io.hpp"

namespace exo::drivers::at_mio16 {

struct Config {
  Coding coding = Coding::kStraightBinary;
  // comedi sets command-register-1 bit 0 to get straight binary although the bit is named
  // for two's complement; the board decides which reading holds.
  bool coding_bit_set_for_straight = true;
};

struct Sample {
  std::int16_t counts = 0;  // signed, -2048 (-FS) .. 2047 (+FS - 1 LSB), 0 = 0 V
  double volts = 0.0;       // at the input pin, gain removed
  bool at_rail = false;     // the converter sat at either end of its range
};

inline constexpr std::size_t kInitSteps = 8;

class AtMio16 {
 public:
  constexpr AtMio16(ports::Port base, Config cfg) : base_(base), cfg_(cfg) {}

  // Resets the card (command registers, mux/gain, FIFO, interrupt), selects the coding and
  // probes it (kProbeClearMask): kNotPresent when nothing answers, kVerifyFailed when the
  // status shows data or an error after the clear. On failure the driver stays not ready.
  Status init(ports::PortIo& io);
  // One polled conversion of `channel` at gain index `gain_index`.
  Result<Sample> read(unsigned channel, unsigned gain_index = 0);

  // The init sequence as data, for tests and for a run-time re-check.
  constexpr std::array<RegOp, kInitSteps> init_table() const {
    return {RegOp::out16(u16(Reg::kCommand1), 0),
            RegOp::out16(u16(Reg::kCommand2), 0),
            RegOp::out16(u16(Reg::kMuxGain), 0),
            RegOp::out16(u16(Reg::kMuxCounter), 0),
            RegOp::out16(u16(Reg::kAdClear), 0),
            RegOp::out16(u16(Reg::kInt2Clear), 0),
            RegOp::out16(u16(Reg::kCommand1), command1()),
            RegOp::check16(u16(Reg::kStatus), kProbeClearMask, 0)};
  }
  constexpr std::uint16_t command1() const {
    const bool straight = cfg_.coding == Coding::kStraightBinary;
    return (straight == cfg_.coding_bit_set_for_straight) ? u16(Command1::k2sCompAdc) : std::uint16_t{0};
  }

  // Raw FIFO word -> signed counts for this coding (12 bits used).
  static constexpr std::int16_t to_counts(std::uint16_t raw, Coding coding) {
    const std::int32_t code = raw & kAdcMask;
    if (coding == Coding::kStraightBinary) return static_cast<std::int16_t>(code - kAdcHalfScale);
    return static_cast<std::int16_t>(code >= kAdcHalfScale ? code - 2 * kAdcHalfScale : code);
  }
  // Signed counts -> volts at the input: V = counts * 10 V / 2048 / gain. At gain 1 (the rig's)
  // without the division: x / 1 is x for every x.
  static constexpr double to_volts(std::int32_t counts, unsigned gain_index) {
    const double v = static_cast<double>(counts) * kBipolarFullScaleV / static_cast<double>(kAdcHalfScale);
    const std::uint16_t gain = kGain[gain_index < kGainCount ? gain_index : 0];
    return gain == 1 ? v : v / static_cast<double>(gain);
  }

  const DriverCounters& counters() const { return counters_; }
  std::uint32_t conversions() const { return conversions_; }
  bool ready() const { return io_ != nullptr; }
  ports::Port base() const { return base_; }
  // The check that failed at init (failed == false when init passed).
  const CheckFailure& probe() const { return probe_; }

 private:
  ports::Port port(Reg r) const { return static_cast<ports::Port>(base_ + u16(r)); }

  ports::Port base_;
  Config cfg_;
  ports::PortIo* io_ = nullptr;
  DriverCounters counters_{};
  CheckFailure probe_{};
  std::uint32_t conversions_ = 0;
};

}  // namespace exo::drivers::at_mio16
