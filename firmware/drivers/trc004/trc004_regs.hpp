// Trident Robotics TRC004 PUMA interface, reached through a TRC006 ISA card.
// Source: Trident's own demo library ROBOT.H / ROBOT.C (R. Voyles, Trident Robotics and
// Research, v4.3, 2000; TRC004 rev E/F), which names the offsets, masks and DAC scaling below.
// See docs/hardware/trc004.md.
#pragma once
#include <cstdint>

namespace exo::drivers::trc004 {

inline constexpr std::uint16_t kExtent = 0x40;  // ROBOT.C maps 0x40 bytes at the base
inline constexpr unsigned kJoints = 6;
inline constexpr unsigned kAdcChannels = 8;     // [A] mux select is 3 bits wide in our model

// 16-bit registers.
enum class Reg : std::uint16_t {
  kIndexBase = 0x00,  // R: encoder count latched at the index pulse, joint j at +2j
  kStatus = 0x0C,     // R: status
  kCountBase = 0x10,  // R: encoder count (16-bit, wraps), joint j at +2j
  kAdcValue = 0x1C,   // R: ADC result, 12 bits left-justified (rev F, AD7891)
  kAdcStart = 0x1E,   // R: start strobe on rev E (8-bit ADC); unused on rev F
  kLoadBase = 0x20,   // W: encoder preset, joint j at +2j
  kAdcMux = 0x2C,     // W: ADC mux select and start (rev F)
  kDiscrete = 0x2E,   // W: discrete outputs
  kDacBase = 0x30,    // W: torque DAC, joint j at +2j
};
constexpr std::uint16_t index_offset(unsigned j) { return static_cast<std::uint16_t>(0x00 + 2 * j); }
constexpr std::uint16_t count_offset(unsigned j) { return static_cast<std::uint16_t>(0x10 + 2 * j); }
constexpr std::uint16_t load_offset(unsigned j) { return static_cast<std::uint16_t>(0x20 + 2 * j); }
constexpr std::uint16_t dac_offset(unsigned j) { return static_cast<std::uint16_t>(0x30 + 2 * j); }

// Status register bits.
enum class StatusBit : std::uint16_t {
  kCalibrated = 0x0040,   // CALIB_MASK: the calibration marker set through the discrete word
  kIndexSeen0 = 0x0100,   // index pulse seen on joint j: kIndexSeen0 << j
  kAdcBusy = 0x4000,      // ADC_STAT_MASK: conversion in progress
  kArmPowerOn = 0x8000,   // POWER_ON_MASK: arm power is on
};

// Discrete output register bits.
enum class Discrete : std::uint16_t {
  kArmPowerEnable = 0x0001,  // POWER_BIT
  kHandOpen = 0x0002,
  kHandClosed = 0x0004,
  kCalibrated = 0x0040,      // CALIB_BIT
  kJoint6Overflow = 0x0080,  // JT6_OVRFLO_BIT
  kIndexArm0 = 0x0100,       // arm the index latch of joint j: kIndexArm0 << j
  kAllIndexArms = 0x3F00,
  kAdcDoneMask = 0x4000,     // ADC_MASK_BIT: enables the conversion-done flag
};

// ADC command (rev F, AD7891): (channel << kAdcMuxShift) | kAdcCommand written to kAdcMux.
inline constexpr std::uint16_t kAdcCommand = 0x0050;
inline constexpr unsigned kAdcMuxShift = 7;
inline constexpr std::uint16_t kAdcValueMask = 0xFFF0;
inline constexpr double kAdcVoltsPerLsb16 = 0.0003052;  // ROBOT.C: volts = 0.0003052 * (raw & 0xFFF0)

// DACs: 12-bit offset binary; 0x800 is 0 V; the output amplifiers invert (ROBOT.H).
inline constexpr std::uint16_t kDacZero = 0x0800;
inline constexpr std::uint16_t kDacMin = 0x0000;
inline constexpr std::uint16_t kDacMax = 0x0FFF;
inline constexpr double kDacCountsPerVolt = -204.8;  // DAC_BITS_PER_VOLT

// Probe. (1) Right after init's safe outputs no ADC conversion is in progress (none was started;
// one lasts ~1.6 us), so the status cannot show kAdcBusy [A]; an empty slot reads 0xFFFF, busy
// set. (2) An uncalibrated arm's encoders are preset anyway (ROBOT.C presets them to 0): first to
// kProbePreset, whose high byte must read back from every count register (the low byte leaves
// +-128 counts for an arm that moves meanwhile) [A]; then to 0. A calibrated arm keeps its
// counts, so only (1) applies. The card has no documented ID register.
inline constexpr std::uint16_t kProbePreset = 0xA580;
inline constexpr std::uint16_t kProbePresetMask = 0xFF00;

// ROBOT.C waits for the ADC without a bound; we bound it. An AD7891 converts in ~1.6 us.
inline constexpr unsigned kAdcPolls = 64;

}  // namespace exo::drivers::trc004
