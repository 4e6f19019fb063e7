// Safety supervisor: INIT -> READY -> ACTIVE, and SAFE_STOP latched with its cause.
// SAFE_STOP zeroes the coil current and the exoskeleton motors and holds the PUMA; leaving
// it takes an explicit command (clear_and_ready()).
#pragma once
#include <array>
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
  // Every detector reports here; the supervisor alone latches. A cause not latched yet latches
  // SAFE_STOP (further causes are recorded too); one already latched is only counted. After the
  // clear, the same cause reported again latches again.
  void report(Fault f) {
    reports_.inc();
    if (faults_.has(f)) return;
    if (state_ != SupervisorState::kSafeStop) first_cause_ = f;
    faults_.set(f);
    state_ = SupervisorState::kSafeStop;
    latch_count_.inc();
  }
  // The explicit command that leaves SAFE_STOP (NMT reset node). The detectors' streaks restart
  // (SafetyMonitor watches clear_count()).
  bool clear_and_ready() {
    if (state_ != SupervisorState::kSafeStop) return false;
    faults_.clear();
    first_cause_ = Fault::kCount;
    state_ = SupervisorState::kReady;
    clear_count_.inc();
    return true;
  }
  std::uint32_t clear_count() const { return clear_count_; }
  // SAFE_STOP with a cause whose table row brakes the PUMA (it cannot be held: no power, joint
  // response not trusted); otherwise SAFE_STOP holds it.
  bool puma_braked() const {
    if (state_ != SupervisorState::kSafeStop) return false;
    for (const FaultInfo& f : kFaultTable)
      if (faults_.has(f.fault) && f.puma == PumaStop::kBrake) return true;
    return false;
  }
  std::uint32_t reports() const { return reports_; }
  std::uint32_t latch_count() const { return latch_count_; }

 private:
  SupervisorState state_ = SupervisorState::kInit;
  FaultSet faults_{};
  Fault first_cause_ = Fault::kCount;
  Counter latch_count_{}, clear_count_{}, reports_{};
};

// The supervisor's monitors over one tick's sensors and commands (supervise task) and over the
// executive's overrun reports. They report to the Supervisor; the causes other detectors report
// (the heartbeat by the link task, the PUMA's by its glue, the allocation guard, the haptics
// glue's refusals and passivity guard) are listed with their budgets in firmware/core/fault.hpp.
//   driver error    exo_read_errors > 0 (the reads made every tick) in driver_error_streak
//                   consecutive ticks (single errors counted; the PUMA's reads: the PUMA glue);
//   PSD out of range a PSD saturated for psd_out_streak consecutive READY or ACTIVE ticks
//                   (both drive the exoskeleton after the PSD; the coil current is zero from the
//                   first such tick and the tracker holds the last in-range error: haptics.cpp);
//   coil over-current |measured| > overcurrent_a for overcurrent_streak ticks (either sign);
//   coil I^2 t      the thermal integral of the coil current (measured if the board has a monitor,
//                   else commanded) over its limit;
//   coil current mismatch |measured - written command| > coil_mismatch_a + coil_mismatch_frac
//                   |command| for coil_mismatch_streak ticks (boards with a current monitor);
//   exoskeleton response (check_exo) a joint's step in one tick faster than exo_jump_radps (any
//                   state: an encoder glitch, no joint is driven so fast); in READY/ACTIVE (the
//                   motors driven) a runaway, the joint faster than exo_runaway_radps AWAY from
//                   the finger (its PSD error over exo_runaway_err_m, of the other sign than its
//                   speed) for exo_runaway_streak ticks (a motor wired with the wrong sign), or
//                   its motor command at the torque limit for exo_saturated_streak ticks (a joint
//                   that does not follow: dead amplifier or DAC, a jam);
//   overrun streak  overrun_streak overruns in a row (the executive reports each one);
//   stall           one tick that ended more than stall_ns after its slot's end (a stopped or
//                   starved process: SIGSTOP, a long page fault), however short the streak.
struct SafetyLimits {
  std::uint32_t driver_error_streak = 3;
  std::uint32_t psd_out_streak = 20;
  double overcurrent_a = 5.5;  // 10 % over the amplifier's 5 A
  std::uint32_t overcurrent_streak = 3;
  bool has_current_monitor = true;
  control::CoilThermalParams thermal{};
  double dt_s = 1e-3;
  std::uint32_t overrun_streak = 10;
  // 5 periods: the coil loop's 1 ms hold becomes 6 ms, a finger at 0.1 m/s moves 0.6 mm into a
  // wall unrendered (docs/safety.md); well above the RT clock's wake latency (< 100 us p99).
  std::uint64_t stall_ns = 5'000'000;
  // Coil current against its monitor (boards with one): the amplifier follows its command with
  // L/R = 0.14 ms, settled to < 0.1 % by the next tick's read; the monitor's noise is 0.5 mA rms
  // and one ADC/DAC step 2.4 mA. |monitor - written command| over coil_mismatch_a +
  // coil_mismatch_frac |command| for coil_mismatch_streak ticks: a dead DAC, an open coil or a
  // failed amplifier. 0.3 A is 0.56 N of force the scene did not ask for (or missing).
  double coil_mismatch_a = 0.3;
  double coil_mismatch_frac = 0.05;
  std::uint32_t coil_mismatch_streak = 10;
  double coil_limit_a = 5.0;  // RigIo clamps the written command to this
  // Exoskeleton response (docs/safety.md has the nominal margins these were chosen against). A
  // fingertip at 1 m/s moves the proximal joint at 20 rad/s (50 mm coil radius); the shipped
  // scenarios' fastest tick is 9.3 rad/s (clay_dent's release, the exoskeleton following the
  // finger back); the scenario's 400-count encoder glitch is a 63 mrad step.
  double exo_jump_radps = 30.0;
  // Tracking moves a joint toward the finger (speed and PSD error of one sign); 6 rad/s is the
  // rig's joint speed limit (rig::kExoVelocityLimitRadS), 1 mm PSD error 25 times its noise.
  double exo_runaway_radps = 6.0;
  double exo_runaway_err_m = 0.001;
  std::uint32_t exo_runaway_streak = 10;
  std::array<double, 2> exo_torque_limit_nm{2.0, 2.0};    // rig::kExoTorqueLimitNm
  std::uint32_t exo_saturated_streak = 250;
  // Exoskeleton motor command against its encoder (a momentum observer per joint, check_exo_model):
  // the torque the written command gives through the drive of rig.hpp (0.46 N m/V at stall, the
  // back-EMF of the 0.023 N m/A motor through 20:1 on 2 ohm: 20^2 0.023^2 / 2 = 0.106 N m s/rad,
  // the LM12's 5 A current limit: 2.3 N m), less the viscous friction and eq. 2.4-2.5's gravity,
  // plus the coil's reaction on the yoke, against the joint's momentum J omega from its encoder.
  // Its residual r (first order, 1/exo_model_gain_hz) is the torque the model does not explain: a
  // dead DAC or amplifier (the joint does not get the command), a frozen encoder (the joint moves,
  // its encoder says not), a jam. Over exo_model_nm for exo_model_streak ticks in READY/ACTIVE
  // latches "exoskeleton response"; within exo_model_stop_margin_rad of a joint stop the observer
  // restarts (the stop's torque is not modelled); over a late tick's interval it holds (below).
  // Inertia: link plus 20^2 x 1.2e-6 kg m^2 of rotor
  // [A], as the sim's exoskeleton (boards/sim/plant/exo.hpp); docs/safety.md has the nominal margin.
  std::array<double, 2> exo_inertia_kgm2{4e-4 + 400.0 * 1.2e-6, 1.5e-4 + 400.0 * 1.2e-6};  // [A]
  std::array<double, 2> exo_viscous_nms{2e-3, 1e-3};                                        // [A]
  std::array<double, 2> exo_bemf_nms{400.0 * 0.023 * 0.023 / 2.0, 400.0 * 0.023 * 0.023 / 2.0};
  std::array<double, 2> exo_current_limit_nm{20.0 * 0.023 * 5.0, 20.0 * 0.023 * 5.0};
  double exo_model_gain_hz = 20.0;
  double exo_model_nm = 0.05;
  std::uint32_t exo_model_streak = 20;
  double exo_model_stop_margin_rad = 0.02;
  // The intervals between the exoskeleton's readings the joint watches use, in periods (dt_s).
  // Under exo_min_read_periods (the tick that runs at once after an overrun, microseconds after
  // the one before) a reading is skipped by the jump, runaway and model watches: one encoder count
  // (rig::kExoRadPerCount, 0.157 mrad) over 10 us reads as 15.7 rad/s, and an observer restarted
  // on it starts from a false momentum (J w: 0.014 N m s) that it keeps for 20 ticks and more. The
  // next reading's speed spans both intervals. Half a period bounds one count's speed to
  // 0.31 rad/s (its momentum through the observer's gain 0.0055 N m, 11 % of exo_model_nm).
  // Over exo_model_late_periods the reading's speed (an average over the long interval) is the
  // momentum of the interval's middle, not of its end: the model integrates the interval but
  // does not evaluate the residual there (it and its streak hold to the next reading). Over
  // exo_model_gap_periods (only with --stall-ms over its 5 ms) one Euler step is not the joint's
  // motion: that interval and the next are not integrated either, the residual held across them.
  double exo_min_read_periods = 0.5;
  double exo_model_late_periods = 2.5;
  double exo_model_gap_periods = 10.0;
  // The coil's reaction is the monitored current times rig::kCoilNPerA only while the coil sits in
  // the magnet's uniform field: 3 mm of PSD error either side [A] (the sim's field_halfwidth_m);
  // beyond it the force falls off, unknown to the firmware, so the proximal joint's residual is
  // allowed that reaction on top of exo_model_nm.
  double exo_model_field_m = 3e-3;
  // A PSD reading that repeats bit for bit psd_stuck_streak READY/ACTIVE ticks in a row (in range)
  // is a stuck ADC channel or amplifier: the PSD's noise (2 mV rms [A], 0.4 LSB of the 12-bit
  // +-10 V input) and the finger's tremor change the code nearly every tick. Latches "PSD out of
  // range" (the coil's position is not known); docs/safety.md has the longest nominal repeat.
  std::uint32_t psd_stuck_streak = 100;
};

class SafetyMonitor {
 public:
  SafetyMonitor() { derive_thresholds(); }  // the default limits' until configured
  void configure(const SafetyLimits& l);
  const SafetyLimits& limits() const { return lim_; }
  // Reports every cause it finds this tick to sup. tracking: the exoskeleton's motors are driven
  // after the PSD (READY or ACTIVE). exo_gravity_nm: eq. 2.4-2.5 at s.exo_theta_rad, evaluated by
  // the caller (rig::kExoGeometry: the app's, once per tick for the supervisor's drive model and
  // the tracker).
  void check(const SensorFrame& s, const ActuatorFrame& cmd, bool tracking, Supervisor& sup,
             const std::array<double, 2>& exo_gravity_nm);
  // What was written to the DACs this tick (after SAFE_STOP's replacement): the next tick's
  // monitor reading is compared with it.
  void note_written(const ActuatorFrame& a);
  // The executive's report of one overrun: the streak so far and how late the tick ended.
  void on_overrun(std::uint32_t streak, std::uint64_t late_ns, Supervisor& sup);

  std::uint32_t read_error_ticks() const { return read_error_ticks_; }
  std::uint32_t psd_out_ticks() const { return psd_out_ticks_; }
  double thermal_a2s() const { return thermal_.accumulated_a2s(); }
  // The exoskeleton watch's largest figures so far, as fractions of their thresholds (1: trips).
  struct ExoMargins {
    double step = 0.0;            // one tick's speed / exo_jump_radps
    std::uint32_t runaway = 0;    // longest runaway streak [ticks]
    std::uint32_t saturated = 0;  // longest saturated-command streak [ticks]
    double model = 0.0;           // largest |model residual| / exo_model_nm while tracking
    std::uint32_t model_streak = 0;  // longest streak over exo_model_nm while tracking [ticks]
    std::uint32_t psd_repeat = 0;    // longest run of one in-range PSD reading while tracking [ticks]
  };
  ExoMargins exo_margins() const;

 private:
  // After SAFE_STOP was cleared the streaks restart, so a recurring fault is detected afresh
  // within its budget (the thermal integral is kept: it cools on its own).
  void follow_clears(const Supervisor& sup) {
    if (sup.clear_count() == clears_seen_) return;
    clears_seen_ = sup.clear_count();
    driver_streak_ = psd_streak_ = oc_streak_ = coil_mismatch_streak_ = 0;
    exo_runaway_streak_ = exo_saturated_streak_ = {0, 0};
    exo_obs_[0].on = exo_obs_[1].on = false;  // the model observer starts afresh (a hand may have moved the joint)
    psd_repeat_ = {0, 0};
    thermal_.rearm();  // the trip was sticky: a cleared I^2 t fault latched again on every tick
  }
  void derive_thresholds();  // from lim_ (configure)
  void check_coil(const SensorFrame& s, Supervisor& sup);
  void check_exo(const SensorFrame& s, const ActuatorFrame& cmd, bool tracking, Supervisor& sup,
                 const std::array<double, 2>& gravity_nm);
  // Joint j's drive-model residual (check_exo, per joint, before the joint's other watches);
  // coil_n: the coil's force, whose reaction the proximal joint takes.
  void check_exo_model(unsigned j, const SensorFrame& s, double speed_radps, double dt_s, double coil_n, bool tracking,
                       Supervisor& sup, double gravity_nm);
  // The motor commands at their limit (every tick, skipped readings included: no speed).
  void check_exo_saturation(const ActuatorFrame& cmd, bool tracking, Supervisor& sup);
  SafetyLimits lim_{};
  // The limits' thresholds the watches compare with every tick, formed once by configure (the same
  // products and sums of lim_ as in each comparison): the joints' stop margins' edges, the
  // exoskeleton's reading intervals in seconds, the commands' saturation level.
  std::array<double, 2> exo_stop_lo_rad_{}, exo_stop_hi_rad_{}, exo_saturated_nm_{};
  double exo_min_read_s_ = 0.0, exo_model_late_s_ = 0.0, exo_model_gap_s_ = 0.0;
  control::CoilThermal thermal_{};
  std::uint32_t driver_streak_ = 0, psd_streak_ = 0, oc_streak_ = 0;
  std::uint32_t clears_seen_ = 0;
  std::uint32_t coil_mismatch_streak_ = 0;
  double written_coil_a_ = 0.0;
  bool have_written_ = false;
  std::array<double, 2> last_exo_rad_{}, last_exo_err_m_{};
  std::uint64_t last_exo_ns_ = 0;
  bool have_exo_ = false;
  std::array<std::uint32_t, 2> exo_runaway_streak_{}, exo_saturated_streak_{};
  // The model observer per joint: the integral of the modelled torque (and the residual), the
  // momentum it started from, the residual, its streak; the torques written the tick before.
  struct ExoObserver {
    bool on = false;
    bool held = false;  // after a gap: the next reading starts the observer again at its residual
    double p0 = 0.0, integral = 0.0, r = 0.0;
    std::uint32_t streak = 0;
  };
  std::array<ExoObserver, 2> exo_obs_{};
  std::array<double, 2> written_exo_nm_{};
  std::array<double, 2> last_psd_m_{};
  std::array<std::uint32_t, 2> psd_repeat_{};
  ExoMargins exo_max_{};  // step unused (exo_speed_max_radps_), model: the field-edge ticks' only
  // The largest |joint speed| and, away from the field's edge, |model residual|: exo_margins()
  // divides them by their bounds (one division when asked, not two per joint and tick).
  double exo_speed_max_radps_ = 0.0, exo_model_r_max_nm_ = 0.0;
  Counter read_error_ticks_{}, psd_out_ticks_{};
};

}  // namespace exo::app
