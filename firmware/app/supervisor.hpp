// Safety supervisor: INIT -> READY -> ACTIVE, and SAFE_STOP latched with its cause.
// SAFE_STOP zeroes the coil current and the exoskeleton motors and holds the PUMA; leaving
// it takes an explicit command (clear_and_ready()).
#pragma once
#include <cstdint>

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

}  // namespace exo::app
