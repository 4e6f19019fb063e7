// ADAC 5532 DMA digital I/O card reading an ATI Gamma F/T controller's parallel output:
// ASSUMED register map and handshake. No public register map was found for either the
// ADAC 5532 or the 1990s ATI controller's parallel interface. The model below is the nearest
// plausible one, anchored on ATI's own routine for their ISA F/T card (data words read in
// sequence after a new-data status bit, counts-per-force/torque scaling). Every field is an
// assumption [A]; they are all here so the real map changes one place.
// See docs/hardware/adac5532_ft.md.
#pragma once
#include <cstdint>

namespace exo::drivers::adac5532_ft {

inline constexpr std::uint16_t kExtent = 0x10;  // [A]
inline constexpr unsigned kAxes = 6;            // Fx, Fy, Fz, Tx, Ty, Tz (sensor frame)

// 16-bit registers [A].
enum class Reg : std::uint16_t {
  kControl = 0x00,   // W: handshake control
  kStatus = 0x00,    // R: handshake status
  kAxisBase = 0x02,  // R: axis k at 0x02 + 2k, 16-bit two's complement counts
  kSampleStatus = 0x0E,  // R: status of the sample just read (saturation, controller fault)
};
constexpr std::uint16_t axis_offset(unsigned k) { return static_cast<std::uint16_t>(0x02 + 2 * k); }

// Control bits [A].
enum class Control : std::uint16_t {
  kRequest = 0x0001,  // request strobe: the controller latches a sample and raises kReady
};

// Handshake status bits [A].
enum class StatusBit : std::uint16_t {
  kReady = 0x0001,  // a latched sample is ready to read
  kFault = 0x0080,  // the controller reports a fault (power, cable)
};

// Sample status bits [A].
enum class SampleBit : std::uint16_t {
  kSaturated0 = 0x0001,  // gauge k saturated: kSaturated0 << k
  kAllSaturated = 0x003F,
  kControllerError = 0x0100,
};

// Counts beyond this magnitude are not a valid reading [A]: the ATI controller's output words
// stay well inside int16 (Gamma: 133 N / 0.11 N ~ 1209 counts, 11.3 N m / 0.0006 ~ 18833).
inline constexpr std::int16_t kMaxValidCounts = 30000;

// Bound on status polls for one sample [A]: the controller answers within a few us.
inline constexpr unsigned kReadyPolls = 64;

}  // namespace exo::drivers::adac5532_ft
