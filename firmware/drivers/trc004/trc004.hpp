// Trident TRC004 (through a TRC006) driver: six 16-bit encoder counters unwrapped on every
// read, six 12-bit offset-binary torque DACs, arm power and status bits, the ADC.
// Speaks counts (and ADC volts); torque per count, encoder radians and joint offsets are the
// board's (rig.hpp).
#pragma once
#include <array>
#include <cstdint>

#include "firmware/core/status.hpp"
#include "firmware/drivers/common/reg_table.hpp"
#include "firmware/drivers/trc004/trc004_regs.hpp"
#include "firmware/ports/port_io.hpp"

namespace exo::drivers::trc004 {

// Fixed head of init: arm power off and index arming off first (safety), every DAC to 0 V, then
// the probe's first check (no ADC busy).
constexpr std::array<RegOp, 2 + kJoints> init_head_table() {
  std::array<RegOp, 2 + kJoints> t{};
  t[0] = RegOp::out16(u16(Reg::kDiscrete), 0);
  for (unsigned j = 0; j < kJoints; ++j) t[1 + j] = RegOp::out16(dac_offset(j), kDacZero);
  t[1 + kJoints] = RegOp::check16(u16(Reg::kStatus), u16(StatusBit::kAdcBusy), 0);
  return t;
}
// Uncalibrated arm only: every encoder preset to kProbePreset, then each count read back.
constexpr std::array<RegOp, 2 * kJoints> preset_probe_table() {
  std::array<RegOp, 2 * kJoints> t{};
  for (unsigned j = 0; j < kJoints; ++j) {
    t[j] = RegOp::out16(load_offset(j), kProbePreset);
    t[kJoints + j] = RegOp::check16(count_offset(j), kProbePresetMask, kProbePreset);
  }
  return t;
}
// When the arm reports itself uncalibrated, every encoder is preset to 0 (as ROBOT.C does).
constexpr std::array<RegOp, kJoints> preset_zero_table() {
  std::array<RegOp, kJoints> t{};
  for (unsigned j = 0; j < kJoints; ++j) t[j] = RegOp::out16(load_offset(j), 0);
  return t;
}
static_assert(table_fits(init_head_table(), kExtent) && table_fits(preset_zero_table(), kExtent) &&
              table_fits(preset_probe_table(), kExtent));

// Signed change between two 16-bit counter readings (less than 2^15 counts between reads).
constexpr std::int32_t delta16(std::uint16_t now, std::uint16_t before) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(now - before));
}

class Trc004 {
 public:
  constexpr explicit Trc004(ports::Port base) : base_(base) {}

  // Safe outputs, probe, calibration check, encoder presets when uncalibrated, unwrap origin.
  // kNotPresent / kVerifyFailed (a probe check failed): not ready, outputs already written safe.
  Status init(ports::PortIo& io);

  // Reads all six counters and unwraps them. `out[j]` is the 64-bit count; at init it equals
  // the counter's signed 16-bit reading, so a calibrated arm keeps its absolute position.
  Status read_encoders(std::array<std::int64_t, kJoints>& out);
  Result<std::uint16_t> read_status();
  // The index-latched count of joint j.
  Result<std::int16_t> read_index(unsigned joint);

  // DAC j at 0x800 + offset_counts; clamped to 0..0xFFF (then kOutOfRange, still written).
  Status write_dac(unsigned joint, std::int32_t offset_counts);
  Status write_all_zero();
  // Arm power enable (discrete bit 0). The arm only powers up if its own switch allows;
  // read_status() tells (kArmPowerOn).
  Status set_arm_power(bool enable);

  // One ADC conversion (bounded wait). Returns the 12-bit left-justified word masked.
  Result<std::uint16_t> read_adc(unsigned channel);
  static constexpr double adc_volts(std::uint16_t word) { return kAdcVoltsPerLsb16 * static_cast<double>(word & kAdcValueMask); }
  // DAC code -> output volts (after the inverting amplifier's sign convention of ROBOT.H).
  static constexpr double dac_volts(std::uint16_t code) {
    return (static_cast<double>(code) - static_cast<double>(kDacZero)) / kDacCountsPerVolt;
  }

  const DriverCounters& counters() const { return counters_; }
  bool calibrated_at_init() const { return calibrated_; }
  std::uint16_t discrete() const { return discrete_; }
  std::uint16_t last_dac_code(unsigned j) const { return j < kJoints ? dac_[j] : kDacZero; }
  bool ready() const { return io_ != nullptr; }
  const CheckFailure& probe() const { return probe_; }

 private:
  ports::Port port(std::uint16_t off) const { return static_cast<ports::Port>(base_ + off); }
  void write_discrete(std::uint16_t v);

  ports::Port base_;
  ports::PortIo* io_ = nullptr;
  CheckFailure probe_{};
  std::uint16_t discrete_ = 0;  // shadow of the write-only discrete register
  bool calibrated_ = false;
  std::array<std::uint16_t, kJoints> last_{};
  std::array<std::int64_t, kJoints> pos_{};
  std::array<std::uint16_t, kJoints> dac_{};
  DriverCounters counters_{};
};

}  // namespace exo::drivers::trc004
