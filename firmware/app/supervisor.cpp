#include "firmware/app/supervisor.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/core/clamp.hpp"
#include "firmware/rig/exo_geometry.hpp"
#include "firmware/rig/rig.hpp"

namespace exo::app {
namespace {
// std::fmax, the same result (the larger; of equal ones the second; a NaN argument gives the
// other) without the libm call GCC makes for it (it inlines it only with -ffinite-math-only). The
// clamps to +-limit: clamp_between (firmware/core/clamp.hpp), fmax(-limit, fmin(limit, x)) alike.
double max_of(double a, double b) { return a > b || b != b ? a : b; }
}  // namespace

void SafetyMonitor::configure(const SafetyLimits& l) {
  lim_ = l;
  thermal_ = control::CoilThermal(l.thermal);
  derive_thresholds();
}

void SafetyMonitor::derive_thresholds() {
  for (unsigned j = 0; j < 2; ++j) {
    exo_stop_lo_rad_[j] = rig::kExoJointMinRad[j] + lim_.exo_model_stop_margin_rad;
    exo_stop_hi_rad_[j] = rig::kExoJointMaxRad[j] - lim_.exo_model_stop_margin_rad;
    exo_saturated_nm_[j] = 0.99 * lim_.exo_torque_limit_nm[j];
  }
  exo_min_read_s_ = lim_.exo_min_read_periods * lim_.dt_s;
  exo_model_late_s_ = lim_.exo_model_late_periods * lim_.dt_s;
  exo_model_gap_s_ = lim_.exo_model_gap_periods * lim_.dt_s;
}

void SafetyMonitor::note_written(const ActuatorFrame& a) {
  const double i = std::isfinite(a.coil_current_a) ? a.coil_current_a : 0.0;  // RigIo writes 0 for NaN
  written_coil_a_ = clamp_between(-lim_.coil_limit_a, lim_.coil_limit_a, i);
  for (unsigned j = 0; j < 2; ++j) {  // as RigIo::write_exo clamps them
    const double t = std::isfinite(a.exo_torque_nm[j]) ? a.exo_torque_nm[j] : 0.0;
    written_exo_nm_[j] = clamp_between(-lim_.exo_torque_limit_nm[j], lim_.exo_torque_limit_nm[j], t);
  }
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

// Inline in check_exo, its one caller (per joint).
[[gnu::always_inline]] inline void SafetyMonitor::check_exo_model(unsigned j, const SensorFrame& s, double speed_radps,
                                                                  double dt_s, double coil_n, bool tracking,
                                                                  Supervisor& sup, double gravity_nm) {
  ExoObserver& o = exo_obs_[j];
  const double th = s.exo_theta_rad[j], w = speed_radps;
  const bool near_stop = th < exo_stop_lo_rad_[j] || th > exo_stop_hi_rad_[j];
  const double p = lim_.exo_inertia_kgm2[j] * w;
  if (!have_exo_ || !have_written_ || near_stop || !o.on) {
    o = ExoObserver{};
    o.on = have_exo_ && have_written_ && !near_stop;
    o.p0 = p;
    return;
  }
  // A reading over exo_model_gap_periods after the last (the stall detector guards the time
  // itself; --stall-ms may allow long ones): one Euler step of the model over it is not the
  // joint's motion. Neither it nor the interval after it (which would start from its speed, an
  // average over the long interval) is integrated: the residual and its streak hold, and the
  // observer starts again from the next reading's momentum at that residual.
  const bool gap = dt_s > exo_model_gap_s_;
  if (gap || o.held) {
    o.held = gap;
    o.integral = 0.0;
    o.p0 = p - o.r / lim_.exo_model_gain_hz;
    return;
  }
  // The interval just measured ran on the command written the tick before.
  const double motor_nm = clamp_between(-lim_.exo_current_limit_nm[j], lim_.exo_current_limit_nm[j],
                                       written_exo_nm_[j] - lim_.exo_bemf_nms[j] * w);
  const double ext_nm = j == 0 ? -coil_n * rig::kExoCoilRadiusM : 0.0;
  o.integral += (motor_nm - lim_.exo_viscous_nms[j] * w - gravity_nm + ext_nm + o.r) * dt_s;
  // A late reading (over exo_model_late_periods): its speed is the average over the long interval,
  // its momentum that of the interval's middle, not of its end: integrated, not evaluated (the
  // residual and its streak hold; the next reading's momentum is again that of a short interval).
  if (dt_s > exo_model_late_s_) return;
  o.r = lim_.exo_model_gain_hz * (p - o.p0 - o.integral);
  const bool field_edge = j == 0 && (s.psd_saturated[0] || std::fabs(s.psd_err_m[0]) > lim_.exo_model_field_m);
  const double bound = lim_.exo_model_nm + (field_edge ? std::fabs(ext_nm) : 0.0);
  // The margin: the largest |r| over the constant bound, divided when asked (exo_margins: correct
  // rounding is monotonic, so the quotient of the largest is the largest quotient, bit for bit);
  // at the field's edge, where the bound moves, the quotient itself (rare).
  if (tracking && field_edge) exo_max_.model = max_of(exo_max_.model, std::fabs(o.r) / bound);
  if (tracking && !field_edge) exo_model_r_max_nm_ = max_of(exo_model_r_max_nm_, std::fabs(o.r));
  if (tracking && std::fabs(o.r) > bound) {
    exo_max_.model_streak = std::max(exo_max_.model_streak, ++o.streak);
    if (o.streak >= lim_.exo_model_streak) sup.report(Fault::kExoResponse);
  } else {
    o.streak = 0;
  }
}

void SafetyMonitor::check_exo(const SensorFrame& s, const ActuatorFrame& cmd, bool tracking, Supervisor& sup,
                              const std::array<double, 2>& gravity_nm) {
  // The time since the previous reading as measured (a late or skipped tick moved the joints for
  // longer; none: the same sample again, as the sim shows within one plant step); the nominal
  // period where the reads carry no time.
  const double dt = !have_exo_ || s.read_ns == 0 || last_exo_ns_ == 0 ? lim_.dt_s
                    : s.read_ns > last_exo_ns_                         ? static_cast<double>(s.read_ns - last_exo_ns_) * 1e-9
                                                                        : 0.0;
  if (dt < exo_min_read_s_) {
    // A reading too soon after the last one (the tick that runs at once after an overrun, a few
    // us after the one before): one encoder count over that interval reads as rad/s, no speed.
    // The joint watches keep the last reading and take the next one's speed over both intervals;
    // only the saturation watch (no speed) counts the tick.
    check_exo_saturation(cmd, tracking, sup);
    return;
  }
  last_exo_ns_ = s.read_ns;
  const double coil_n = rig::kCoilNPerA * (lim_.has_current_monitor ? s.coil_current_a : written_coil_a_);
  for (unsigned j = 0; j < 2; ++j) {
    const double speed = have_exo_ ? (s.exo_theta_rad[j] - last_exo_rad_[j]) / dt : 0.0;
    check_exo_model(j, s, speed, dt, coil_n, tracking, sup, gravity_nm[j]);
    last_exo_rad_[j] = s.exo_theta_rad[j];
    exo_speed_max_radps_ = max_of(exo_speed_max_radps_, std::fabs(speed));  // over the bound: exo_margins
    if (std::fabs(speed) > lim_.exo_jump_radps) sup.report(Fault::kExoResponse);
    // Away from the finger: the PSD error (finger minus yoke) and the joint's speed of opposite
    // signs. A PSD at its rail keeps its last in-range error: the coil left on that side.
    if (!s.psd_saturated[j]) last_exo_err_m_[j] = s.psd_err_m[j];
    const double e = last_exo_err_m_[j];
    const bool away = std::fabs(speed) > lim_.exo_runaway_radps && std::fabs(e) > lim_.exo_runaway_err_m && e * speed < 0.0;
    if (tracking && away) {
      exo_max_.runaway = std::max(exo_max_.runaway, ++exo_runaway_streak_[j]);
      if (exo_runaway_streak_[j] >= lim_.exo_runaway_streak) sup.report(Fault::kExoResponse);
    } else {
      exo_runaway_streak_[j] = 0;
    }
  }
  check_exo_saturation(cmd, tracking, sup);
  have_exo_ = true;
}

void SafetyMonitor::check_exo_saturation(const ActuatorFrame& cmd, bool tracking, Supervisor& sup) {
  for (unsigned j = 0; j < 2; ++j) {
    if (tracking && std::fabs(cmd.exo_torque_nm[j]) >= exo_saturated_nm_[j]) {
      exo_max_.saturated = std::max(exo_max_.saturated, ++exo_saturated_streak_[j]);
      if (exo_saturated_streak_[j] >= lim_.exo_saturated_streak) sup.report(Fault::kExoResponse);
    } else {
      exo_saturated_streak_[j] = 0;
    }
  }
}

void SafetyMonitor::check(const SensorFrame& s, const ActuatorFrame& cmd, bool tracking, Supervisor& sup,
                          const std::array<double, 2>& exo_gravity_nm) {
  follow_clears(sup);
  auto pick = [&sup](Fault f) { sup.report(f); };
  // The streak of the reads made every tick: a PUMA read's error (every third slot) in 3 ticks in
  // a row only means slots were skipped between them (the F/T's errors while it is saturated).
  if (s.read_errors > 0) read_error_ticks_.inc();
  if (s.exo_read_errors > 0) {
    if (++driver_streak_ >= lim_.driver_error_streak) pick(Fault::kDriverError);
  } else {
    driver_streak_ = 0;
  }
  if (tracking && (s.psd_saturated[0] || s.psd_saturated[1])) {
    psd_out_ticks_.inc();
    if (++psd_streak_ >= lim_.psd_out_streak) pick(Fault::kPsdOutOfRange);
  } else {
    psd_streak_ = 0;
  }
  for (unsigned j = 0; j < 2; ++j) {
    const bool same = !s.psd_saturated[j] && s.psd_err_m[j] == last_psd_m_[j];
    last_psd_m_[j] = s.psd_err_m[j];
    psd_repeat_[j] = tracking && same ? psd_repeat_[j] + 1 : 0;
    exo_max_.psd_repeat = std::max(exo_max_.psd_repeat, psd_repeat_[j]);
    if (psd_repeat_[j] >= lim_.psd_stuck_streak) sup.report(Fault::kPsdOutOfRange);
  }
  const double i = lim_.has_current_monitor ? s.coil_current_a : cmd.coil_current_a;
  if (lim_.has_current_monitor && std::fabs(i) > lim_.overcurrent_a) {
    if (++oc_streak_ >= lim_.overcurrent_streak) pick(Fault::kCoilOverCurrent);
  } else {
    oc_streak_ = 0;
  }
  if (!thermal_.update(i, lim_.dt_s)) pick(Fault::kCoilI2t);
  check_coil(s, sup);
  check_exo(s, cmd, tracking, sup, exo_gravity_nm);
}

SafetyMonitor::ExoMargins SafetyMonitor::exo_margins() const {
  ExoMargins m = exo_max_;
  m.step = exo_speed_max_radps_ / lim_.exo_jump_radps;
  m.model = max_of(m.model, exo_model_r_max_nm_ / lim_.exo_model_nm);
  return m;
}

void SafetyMonitor::on_overrun(std::uint32_t streak, std::uint64_t late_ns, Supervisor& sup) {
  if (late_ns > lim_.stall_ns) sup.report(Fault::kStall);
  // The executive's streak does not know about clears: one that started before the reset and
  // goes on after it latches again, as a new streak would.
  if (streak >= lim_.overrun_streak) sup.report(Fault::kOverrunStreak);
}

}  // namespace exo::app
