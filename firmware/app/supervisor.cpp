#include "firmware/app/supervisor.hpp"

#include <cmath>

namespace exo::app {

void SafetyMonitor::note_written(const ActuatorFrame& a) {
  const double i = std::isfinite(a.coil_current_a) ? a.coil_current_a : 0.0;  // RigIo writes 0 for NaN
  written_coil_a_ = std::fmax(-lim_.coil_limit_a, std::fmin(lim_.coil_limit_a, i));
  have_written_ = true;
}

void SafetyMonitor::check_coil(const SensorFrame& s, Supervisor& sup) {
  if (!lim_.has_current_monitor || !have_written_) return;
  const double bound = lim_.coil_mismatch_a + lim_.coil_mismatch_frac * std::fabs(written_coil_a_);
  if (std::fabs(s.coil_current_a - written_coil_a_) > bound) {
    if (++coil_mismatch_streak_ >= lim_.coil_mismatch_streak) sup.report(Fault::kCoilCurrent);
  } else {
    coil_mismatch_streak_ = 0;
  }
}

void SafetyMonitor::check(const SensorFrame& s, const ActuatorFrame& cmd, bool active, Supervisor& sup) {
  follow_clears(sup);
  auto pick = [&sup](Fault f) { sup.report(f); };
  if (s.read_errors > 0) {
    read_error_ticks_.inc();
    if (++driver_streak_ >= lim_.driver_error_streak) pick(Fault::kDriverError);
  } else {
    driver_streak_ = 0;
  }
  if (active && s.psd_saturated[0]) {
    psd_out_ticks_.inc();
    if (++psd_streak_ >= lim_.psd_out_streak) pick(Fault::kPsdOutOfRange);
  } else {
    psd_streak_ = 0;
  }
  const double i = lim_.has_current_monitor ? s.coil_current_a : cmd.coil_current_a;
  if (lim_.has_current_monitor && std::fabs(i) > lim_.overcurrent_a) {
    if (++oc_streak_ >= lim_.overcurrent_streak) pick(Fault::kCoilOverCurrent);
  } else {
    oc_streak_ = 0;
  }
  if (!thermal_.update(i, lim_.dt_s)) pick(Fault::kCoilI2t);
  check_coil(s, sup);
}

void SafetyMonitor::on_overrun(std::uint32_t streak, std::uint64_t late_ns, Supervisor& sup) {
  if (late_ns > lim_.stall_ns) sup.report(Fault::kStall);
  // The executive's streak does not know about clears: one that started before the reset and
  // goes on after it latches again, as a new streak would.
  if (streak >= lim_.overrun_streak) sup.report(Fault::kOverrunStreak);
}

}  // namespace exo::app
