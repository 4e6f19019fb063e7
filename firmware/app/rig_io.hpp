// RigIo: binds the five card drivers to the rig's constants (firmware/rig/rig.hpp, which
// the sim board shares) and converts between driver counts/volts and the SI frames of a tick.
// The drivers hold no physics; every scale factor and limit used here comes from rig.hpp.
#pragma once
#include <array>
#include <cstdint>
#include <cstdio>

#include "firmware/app/signals.hpp"
#include "firmware/core/status.hpp"
#include "firmware/drivers/adac5532_ft/adac5532_ft.hpp"
#include "firmware/drivers/at_ao10/at_ao10.hpp"
#include "firmware/drivers/at_mio16/at_mio16.hpp"
#include "firmware/drivers/tech80_5312b/tech80_5312b.hpp"
#include "firmware/drivers/trc004/trc004.hpp"
#include "firmware/ports/port_io.hpp"
#include "firmware/rig/rig.hpp"

namespace exo::app {

struct RigIoCounters {
  std::uint32_t read_errors = 0;    // driver reads that returned an error status
  std::uint32_t write_errors = 0;   // driver writes that returned an error status
  std::uint32_t psd_saturated = 0;  // PSD samples beyond the sensor's range
  std::uint32_t ft_invalid = 0;     // F/T samples not usable (error, saturation, beyond range)
  std::uint32_t limit_clamps = 0;   // commands clamped to a rig limit
  std::uint32_t bad_commands = 0;   // NaN/inf commands replaced by zero
};

// The largest coil current allowed: 5 A, and no more than the 9.4 N force limit needs.
inline constexpr double kCoilCurrentLimitA =
    rig::kCoilMaxCurrentA < rig::kCoilMaxForceN / rig::kCoilNPerA ? rig::kCoilMaxCurrentA : rig::kCoilMaxForceN / rig::kCoilNPerA;

class RigIo {
 public:
  // Brings every card up (outputs safe first) and probes each. Prints one line per card that
  // failed (its name, region, status and the probe read that failed) and returns the first
  // failure: kNotPresent for a missing card, kVerifyFailed, or the driver's own status.
  Status init(ports::PortIo& io, std::FILE* err);

  void read_exo(SensorFrame& s);   // 5312B encoders, AT-MIO-16 PSDs and coil monitor
  // TRC004 encoders (unwrapped every call), status, and one joint's pot (round-robin over the six,
  // rig::kPumaPotConversions conversions averaged; the first failed conversion ends the reading:
  // counted, s.puma_pot_joint = kNoPot, s.puma_pot_failed).
  void read_puma(SensorFrame& s);
  void read_ft(SensorFrame& s);    // ADAC 5532: six axes through the calibration matrix
  void write_exo(const ActuatorFrame& a);   // AT-AO-10: coil current and the two motors
  void write_puma(const ActuatorFrame& a);  // TRC004: six torques and arm power
  void write_safe();                        // every DAC to 0 V, arm power off
  Status bias_ft();                         // the next F/T sample becomes the zero

  const RigIoCounters& counters() const { return counters_; }
  bool ready() const { return ready_; }
  // Sum of every driver's own error counters.
  std::uint32_t driver_errors() const;

  // SI conversions, public so tests and the sim can use the same arithmetic.
  static double exo_joint_rad(unsigned i, std::int64_t counts);
  static void puma_joints_rad(const std::array<std::int64_t, 6>& counts, std::array<double, 6>& q);
  static std::int32_t puma_dac_counts(unsigned j, double torque_nm);

  drivers::at_mio16::AtMio16 mio{rig::kMioRegion.base, {rig::kMioCoding, rig::kMioCodingBitSetForStraight}};
  drivers::at_ao10::AtAo10 ao{rig::kAoRegion.base, {rig::kAoCoding}};
  drivers::tech80_5312b::Tech80_5312b enc{rig::kEncRegion.base};
  drivers::trc004::Trc004 trc{rig::kTrcRegion.base};
  drivers::adac5532_ft::Adac5532Ft ft{rig::kFtRegion.base};

 private:
  static void report_init_failure(const ports::Region& r, Status s, const drivers::CheckFailure& why, std::FILE* err);
  void note_read(Status st, SensorFrame& s);
  void note_write(Status st);
  double limit(double v, double lim);

  RigIoCounters counters_{};
  // A frozen F/T (a controller answering with one old sample): all six raw counts unchanged in
  // kFtFrozenReads reads in a row makes the reading invalid (the PUMA glue latches "F/T sensor"
  // after 3 such). The gauges' noise (0.3 counts rms per axis [A]) repeats all six in one read
  // about a third of the time, 19 times in a row about once in 10^10.
  static constexpr unsigned kFtFrozenReads = 20;
  std::array<std::int32_t, 6> ft_last_counts_{};
  unsigned ft_same_reads_ = 0;
  unsigned pot_next_ = 0;  // the joint whose pot the next read_puma converts
  bool ready_ = false;
  bool arm_power_written_ = false;
  bool arm_power_state_ = false;
};

}  // namespace exo::app
