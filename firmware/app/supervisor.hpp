// Safety supervisor: INIT -> READY -> ACTIVE, and SAFE_STOP latched with its cause.
// SAFE_STOP zeroes the coil current and the exoskeleton motors and holds the PUMA; leaving
// it takes an explicit command (clear_and_ready()).
#pragma once
#include <cstdint>

#include "firmware/app/signals.hpp"
#include "firmware/control/coil.hpp"
#include "firmware/core/fault.hpp"

namespace exo::app {

enum class SupervisorState : std::uint8_t { kInit = 0, kReady = 1, kActive = 2, kSafeStop = 3 };

constexpr const char* to_string(SupervisorState s) {
  switch (s) {
    case SupervisorState::kInit: return "INIT";
    case SupervisorState::kReady: return "READY";
    case SupervisorState::kActive: return "ACTIVE";
    case SupervisorState::kSafeStop: return "SAFE_STOP";
  }
  return "?";
}

class Supervisor {
 public:
  SupervisorState state() const { return state_; }
  const FaultSet& faults() const { return faults_; }
  Fault first_cause() const { return first_cause_; }
  bool safe_stop() const { return state_ == SupervisorState::kSafeStop; }

  void init_done() {
    if (state_ == SupervisorState::kInit) state_ = SupervisorState::kReady;
  }
  // READY -> ACTIVE (e.g. on NMT start). Refused in SAFE_STOP and INIT.
  bool activate() {
    if (state_ != SupervisorState::kReady) return false;
    state_ = SupervisorState::kActive;
    return true;
  }
  // ACTIVE -> READY (NMT stop): outputs to rest, nothing latched.
  void deactivate() {
    if (state_ == SupervisorState::kActive) state_ = SupervisorState::kReady;
  }
  // Latches SAFE_STOP with the cause; further causes are recorded too.
  void latch(Fault f) {
    if (state_ != SupervisorState::kSafeStop) first_cause_ = f;
    faults_.set(f);
    state_ = SupervisorState::kSafeStop;
    latch_count_.inc();
  }
  // The explicit command that leaves SAFE_STOP.
  bool clear_and_ready() {
    if (state_ != SupervisorState::kSafeStop) return false;
    faults_.clear();
    state_ = SupervisorState::kReady;
    return true;
  }
  std::uint32_t latch_count() const { return latch_count_; }

 private:
  SupervisorState state_ = SupervisorState::kInit;
  FaultSet faults_{};
  Fault first_cause_ = Fault::kCount;
  Counter latch_count_{};
};

// The supervisor's monitors over one tick's sensors and commands (supervise task). Causes it
// finds (others are latched where they are detected: the overrun streak by the executive hook,
// the heartbeat by the link task, the allocation guard and the haptics glue's refusals and
// passivity guard in supervise):
//   driver error    read_errors > 0 in driver_error_streak consecutive ticks (single errors counted);
//   PSD out of range the coil's PSD saturated for psd_out_streak consecutive ACTIVE ticks (the
//                   coil current is already zero from the first such tick: haptics.cpp);
//   coil over-current |measured| > overcurrent_a for overcurrent_streak ticks;
//   coil I^2 t      the thermal integral of the coil current (measured if the board has a monitor,
//                   else commanded) over its limit.
struct SafetyLimits {
  std::uint32_t driver_error_streak = 3;
  std::uint32_t psd_out_streak = 20;
  double overcurrent_a = 5.5;  // 10 % over the amplifier's 5 A
  std::uint32_t overcurrent_streak = 3;
  bool has_current_monitor = true;
  control::CoilThermalParams thermal{};
  double dt_s = 1e-3;
};

class SafetyMonitor {
 public:
  void configure(const SafetyLimits& l) {
    lim_ = l;
    thermal_ = control::CoilThermal(l.thermal);
  }
  // Returns the cause to latch, or Fault::kCount when all is well.
  Fault check(const SensorFrame& s, const ActuatorFrame& cmd, bool active);
  // After SAFE_STOP is cleared: streaks restart (the thermal state cools on its own).
  void reset_streaks() { driver_streak_ = psd_streak_ = oc_streak_ = 0; }

  std::uint32_t read_error_ticks() const { return read_error_ticks_; }
  std::uint32_t psd_out_ticks() const { return psd_out_ticks_; }
  double thermal_a2s() const { return thermal_.accumulated_a2s(); }

 private:
  SafetyLimits lim_{};
  control::CoilThermal thermal_{};
  std::uint32_t driver_streak_ = 0, psd_streak_ = 0, oc_streak_ = 0;
  Counter read_error_ticks_{}, psd_out_ticks_{};
};

}  // namespace exo::app
