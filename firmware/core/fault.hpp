// The fault table: every SAFE_STOP cause with its number, name, detector, detection budget, EMCY
// class, what SAFE_STOP does for it and how it is cleared (docs/safety.md is generated from it and
// the fault matrix test). One owner: the supervisor (firmware/app/supervisor.hpp) latches; every
// detector only reports. Also the fault bit set and saturating event counters.
#pragma once
#include <cstdint>

namespace exo {

// A SAFE_STOP cause. The numeric values are part of the link protocol (EMCY kind byte, the
// heartbeat's and telemetry's 16-bit fault bits, 0x2000): append, never renumber. At most 16
// (static_asserts in firmware/link/protocol.cpp tie this to the wire fields).
enum class Fault : std::uint8_t {
  kOverrunStreak = 0,  // the executive missed its deadline N ticks in a row
  kDriverError = 1,    // a driver returned an error past its tolerance
  kPsdOutOfRange = 2,  // the coil left the field / PSD saturated, or its input stuck
  kCoilOverCurrent = 3,
  kCoilI2t = 4,        // coil thermal model over its limit
  kHeartbeatLost = 5,  // host heartbeat missing
  kSceneRefused = 6,   // a scene failed admission while one was required
  kAllocAfterStart = 7,
  kPassivityGuard = 8, // the passivity controller saturated (energy kept growing)
  kPumaLimit = 9,      // joint limit / velocity limit / singularity
  kFtSensor = 10,      // F/T sensor stuck or saturated
  kPumaPowerLost = 11, // arm power commanded on, the TRC004 reports it off (e-stop, amplifier trip)
  kStall = 12,         // one tick ended later than the stall bound (a stopped process, a long overrun)
  kCoilCurrent = 13,   // the coil's current monitor does not follow the command (dead DAC, amplifier)
  kExoResponse = 14,   // an exoskeleton joint jumps, runs away, or does not follow its motor command
  kPumaResponse = 15,  // a PUMA joint's motion no torque within the limits can cause (encoder jump), or
                       // that its written torque does not explain (the torque residual), or an
                       // encoder that disagrees with its joint's pot
  kCount = 16,
};

// CiA 301 emergency error codes and error-register bits used by the table (the link layer's
// names for the same numbers: firmware/link/protocol.hpp, tied by static_asserts there).
namespace cia301 {
inline constexpr std::uint16_t kOutputCurrent = 0x2300;      // current, device output side
inline constexpr std::uint16_t kOutputOverCurrent = 0x2310;  // continuous over-current
inline constexpr std::uint16_t kVoltage = 0x3000;
inline constexpr std::uint16_t kDeviceTemperature = 0x4200;
inline constexpr std::uint16_t kHardware = 0x5000;
inline constexpr std::uint16_t kSoftware = 0x6100;           // internal software
inline constexpr std::uint16_t kDataSet = 0x6300;
inline constexpr std::uint16_t kSensor = 0x7300;             // additional modules: sensor
inline constexpr std::uint16_t kHeartbeatLost = 0x8130;      // life guard / heartbeat error
inline constexpr std::uint16_t kFollowingError = 0x8611;     // CiA 402's following error
inline constexpr std::uint16_t kDeviceSpecific = 0xFF00;
inline constexpr std::uint8_t kRegGeneric = 0x01, kRegCurrent = 0x02, kRegVoltage = 0x04, kRegTemperature = 0x08,
                              kRegCommunication = 0x10, kRegManufacturer = 0x80;
}  // namespace cia301

// What SAFE_STOP does on every latch (the same for every cause, ActuatorFrame::safe() and
// puma_safe_stop): coil current 0, exoskeleton motors 0, and the PUMA either held at the measured
// pose (gravity + PD) or, where the fault says it cannot be held, braked (torques 0, arm power off).
enum class PumaStop : std::uint8_t { kHold = 0, kBrake = 1 };

struct FaultInfo {
  Fault fault;
  const char* name;
  const char* detector;     // who reports it, and on what condition
  std::uint32_t budget_ms;  // onset to latch at the default settings, worst case [ms = ticks]
  std::uint16_t emcy_code;
  std::uint8_t error_register;
  PumaStop puma;            // the PUMA's part of SAFE_STOP for this cause
  const char* clearing;     // how the latch is left
};

namespace fault_detail {
inline constexpr const char* kReset = "NMT reset node (hapticctl nmt reset); latches again if it recurs";
inline constexpr const char* kResetPower = "NMT reset node; the arm stays braked until then (a released e-stop does not power it)";
}  // namespace fault_detail

// One row per Fault, in Fault order (static_assert below). Budgets: the detector's streak times its
// task period, plus the tick in which the report is latched (supervise runs every tick).
inline constexpr FaultInfo kFaultTable[] = {
    {Fault::kOverrunStreak, "overrun streak", "executive reports each overrun; supervisor: N overruns in a row (--overrun-streak, 10)",
     10, cia301::kSoftware, cia301::kRegGeneric, PumaStop::kHold, fault_detail::kReset},
    {Fault::kDriverError, "driver error", "rig I/O: a read error of the exoskeleton's cards (read every tick) in 3 ticks in a row; or the PUMA pots' ADC failing on 3 PUMA reads in a row (PUMA glue: 9 ms)", 9, cia301::kHardware,
     cia301::kRegGeneric, PumaStop::kHold, fault_detail::kReset},
    {Fault::kPsdOutOfRange, "PSD out of range", "safety monitor: a PSD (proximal or distal) saturated 20 READY or ACTIVE ticks in a row (coil current zero, tracker held, from the first), or its reading repeated bit for bit 100 ticks (a stuck input)", 101,
     cia301::kDeviceSpecific, cia301::kRegGeneric | cia301::kRegManufacturer, PumaStop::kHold, fault_detail::kReset},
    {Fault::kCoilOverCurrent, "coil over-current", "safety monitor: monitored current beyond +-5.5 A 3 ticks in a row", 3,
     cia301::kOutputOverCurrent, cia301::kRegGeneric | cia301::kRegCurrent, PumaStop::kHold, fault_detail::kReset},
    {Fault::kCoilI2t, "coil I2t", "safety monitor: the coil's I^2 t integral over its limit (42 A^2 s over 2 A continuous: 2 s at the 5 A clamp from cold, at once when still hot after a reset)", 2010,
     cia301::kDeviceTemperature, cia301::kRegGeneric | cia301::kRegTemperature, PumaStop::kHold, fault_detail::kReset},
    {Fault::kHeartbeatLost, "link heartbeat lost", "link task: no host heartbeat for the host timeout (500 ms)", 501,
     cia301::kHeartbeatLost, cia301::kRegGeneric | cia301::kRegCommunication, PumaStop::kHold, fault_detail::kReset},
    {Fault::kSceneRefused, "scene refused", "haptics: an upload refused while ACTIVE with no scene left to render", 1,
     cia301::kDataSet, cia301::kRegGeneric, PumaStop::kHold, fault_detail::kReset},
    {Fault::kAllocAfterStart, "allocation after start", "allocation guard: any heap allocation after the executive started",
     1, cia301::kSoftware, cia301::kRegGeneric, PumaStop::kHold, fault_detail::kReset},
    {Fault::kPassivityGuard, "passivity guard", "haptics: the passivity controller saturated while energy kept growing", 1,
     cia301::kDeviceSpecific, cia301::kRegGeneric | cia301::kRegManufacturer, PumaStop::kHold, fault_detail::kReset},
    {Fault::kPumaLimit, "PUMA limit", "PUMA glue: a joint outside its range, or an overspeed; unreadable joints (braked)", 3,
     cia301::kDeviceSpecific, cia301::kRegGeneric | cia301::kRegManufacturer, PumaStop::kHold, fault_detail::kReset},
    {Fault::kFtSensor, "F/T sensor",
     "PUMA glue: 3 refused F/T readings in a row while ACTIVE (error, saturated, out of range, or frozen: all six raw "
     "counts unchanged 20 reads in a row)", 69,
     cia301::kHardware, cia301::kRegGeneric, PumaStop::kHold, fault_detail::kReset},
    {Fault::kPumaPowerLost, "PUMA arm power lost", "PUMA glue: arm power asked for, seen on, then reported off 3 reads in a row",
     9, cia301::kVoltage, cia301::kRegGeneric | cia301::kRegVoltage, PumaStop::kBrake, fault_detail::kResetPower},
    {Fault::kStall, "controller stall", "executive reports each overrun; supervisor: one tick ended > 5 ms late (--stall-ms)", 1,
     cia301::kSoftware, cia301::kRegGeneric, PumaStop::kHold, fault_detail::kReset},
    {Fault::kCoilCurrent, "coil current mismatch",
     "safety monitor: monitored current off the written command by > 0.3 A + 5 % for 10 ticks", 11,
     cia301::kOutputCurrent, cia301::kRegGeneric | cia301::kRegCurrent, PumaStop::kHold, fault_detail::kReset},
    {Fault::kExoResponse, "exoskeleton response",
     "safety monitor: a joint faster than 30 rad/s over one tick (any state: encoder jump); READY/ACTIVE: faster "
     "than 6 rad/s away from the finger 10 ticks in a row (runaway), the motor at its torque limit 250 ticks, or the "
     "motor's command against its encoder: the drive's model residual over 0.05 N m 20 ticks (dead DAC, frozen encoder)",
     251, cia301::kFollowingError, cia301::kRegGeneric | cia301::kRegManufacturer, PumaStop::kHold, fault_detail::kReset},
    {Fault::kPumaResponse, "PUMA response",
     "PUMA glue, arm powered: a joint's velocity change between two reads (their measured times) over the abbreviated "
     "model's bound 2 sum|M^-1| (tau_max + |g|) dt + 4 counts (jump: 4 ms); or the torque residual (a momentum observer "
     "on the abbreviated model, K_O 20/s, the F/T's hand wrench through J^T, F/T valid) over 50, 35, 15, 3, 3, 1.5 N m on "
     "joints 1-6 (a torque error 1.5x that: 60 ms; a frozen encoder on a driven joint: 171 ms); or the encoder against "
     "its joint's pot (TRC004 ADC, one joint per read round-robin, 3 conversions averaged) over 60 mV (26-70 mrad by "
     "joint) on 3 readings of the joint in a row (36-54 ms once past it)",
     200, cia301::kFollowingError, cia301::kRegGeneric | cia301::kRegManufacturer, PumaStop::kBrake, fault_detail::kReset},
};

constexpr bool fault_table_in_order() {
  for (unsigned i = 0; i < sizeof(kFaultTable) / sizeof(kFaultTable[0]); ++i) {
    if (static_cast<unsigned>(kFaultTable[i].fault) != i) return false;
    if (!(kFaultTable[i].error_register & cia301::kRegGeneric)) return false;  // CiA 301: bit 0 on any error
    if (kFaultTable[i].budget_ms == 0) return false;
  }
  return true;
}
static_assert(sizeof(kFaultTable) / sizeof(kFaultTable[0]) == static_cast<unsigned>(Fault::kCount),
              "one fault table row per Fault");
static_assert(fault_table_in_order(), "fault table rows in Fault order, generic error bit set, a budget each");

constexpr const FaultInfo& fault_info(Fault f) {
  return kFaultTable[static_cast<unsigned>(f) < static_cast<unsigned>(Fault::kCount) ? static_cast<unsigned>(f) : 0];
}

constexpr const char* to_string(Fault f) {
  return static_cast<unsigned>(f) < static_cast<unsigned>(Fault::kCount) ? fault_info(f).name : "?";
}

// Bit set of faults.
struct FaultSet {
  std::uint32_t bits = 0;
  constexpr void set(Fault f) { bits |= (1u << static_cast<unsigned>(f)); }
  constexpr bool has(Fault f) const { return (bits >> static_cast<unsigned>(f)) & 1u; }
  constexpr bool any() const { return bits != 0; }
  constexpr void clear() { bits = 0; }
};

// Saturating event counter: never wraps back to a small number.
struct Counter {
  std::uint32_t n = 0;
  constexpr void inc() {
    if (n != UINT32_MAX) ++n;
  }
  constexpr void add(std::uint32_t k) { n = k > UINT32_MAX - n ? UINT32_MAX : n + k; }  // k events at once
  constexpr operator std::uint32_t() const { return n; }
};

}  // namespace exo
