// The app's PUMA glue: the control_puma task (every 3 ticks) runs the admittance mode and
// computed torque from sensors.puma_q_rad and sensors.ft and writes actuators.puma_torque_nm;
// in READY and SAFE_STOP it holds the arm where it is (gravity + PD on the abbreviated model).
// Every limit is the rig's (rig.hpp), applied before the first step: joint torques, joint
// speeds, the joint range (measured and of the admittance target), the tool's speed.
// The active scene's mass primitive is the admittance (puma_follow_scene): mass, damping,
// gravity, speed limit and an optional plane wall; a scene without one leaves the base
// configuration (configure()).
// Modes (PumaMode): one transition function, puma_next_mode(), picks each period's mode from the
// supervisor's state, the arm's power and the measured pose; puma_control runs the mode's entry
// action when it changes and then its body.
// Faults: an overspeed or a joint outside its limits latch kPumaLimit; three refused F/T readings
// in a row latch kFtSensor; arm power that came on and then is reported off latches
// kPumaPowerLost (power that never came on only keeps the hold at the measured pose); a joint
// velocity change no torque can cause, a torque residual over its threshold (a joint that does
// not get or does not obey its written torque), or an encoder that disagrees with its joint's pot
// latches kPumaResponse (PumaResponseWatch, PumaResidualWatch, PumaPotWatch); the pots' ADC
// failing on kPumaPotReadings PUMA reads in a row latches kDriverError (PumaPotWatch). The glue
// reports these to the supervisor and keeps no latch of its own. A kinematic fault (singularity,
// reach, joint limit of the target) is counted and the arm holds its last reachable reference.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>

#include "firmware/app/signals.hpp"
#include "firmware/app/supervisor.hpp"
#include "firmware/control/puma_loop.hpp"
#include "firmware/control/puma_trajectory.hpp"
#include "firmware/control/scene.hpp"
#include "firmware/core/fault.hpp"

namespace exo::app {

// What the PUMA side does this period.
enum class PumaMode : std::uint8_t {
  kStart = 0,   // the glue has not run yet
  kUnpowered,   // arm power never came on: the hold follows the measured pose, nothing is controlled
  kHold,        // INIT, READY, SAFE_STOP, or no valid pose: hold the pose captured on entry
  kAdmittance,  // ACTIVE: the hand moves the arm through the admittance (the scene's mode)
  kCircle,      // ACTIVE with the commissioning circle (--puma-circle): joint-space tracking
  kBraked,      // arm power lost, in SAFE_STOP: zero torque, power off, brakes until the reset
};

constexpr const char* to_string(PumaMode m) {
  switch (m) {
    case PumaMode::kStart: return "start";
    case PumaMode::kUnpowered: return "unpowered";
    case PumaMode::kHold: return "hold";
    case PumaMode::kAdmittance: return "admittance";
    case PumaMode::kCircle: return "circle";
    case PumaMode::kBraked: return "braked";
  }
  return "?";
}

// What the transition looks at, all of it measured or latched before the decision.
struct PumaModeInputs {
  SupervisorState state = SupervisorState::kInit;  // before this period's PUMA faults
  bool power_lost = false;      // this period latched "PUMA arm power lost"
  bool pose_valid = false;      // the joint reading is finite
  bool pose_in_range = false;   // ... and within the rig's joint range (else kPumaLimit latches)
  bool arm_power_on = false;    // the TRC004 reports arm power
  bool power_seen_on = false;   // it came on since the glue asked for it
  bool circle = false;          // the commissioning circle replaces the admittance
};

// The one transition function (pure): braked stays braked through SAFE_STOP; an arm whose power
// never came on is only followed; anything but ACTIVE with a valid pose in range holds; ACTIVE
// runs the circle or the admittance.
PumaMode puma_next_mode(PumaMode current, const PumaModeInputs& in);

// PUMA response (fault 15): between two joint readings no torque within the rig's limits can
// change a joint's velocity by more than the abbreviated model allows, 2 sum_k |M^-1|_jk
// (tau_max,k + |g_k(q)|) over the time between the readings (the factor 2 covers the model's
// truncation and the hand's push on the grip), plus kPumaResponseCounts encoder counts of
// quantisation over each interval. A larger change is an encoder jump (noise on the A/B lines, a slipped counter) or a
// joint the model does not describe: latched, and the arm braked (its readings are not trusted).
// Velocities are taken over the joints' sample times (SensorFrame::puma_read_ns): a late
// tick's joints moved for longer. Watched while the arm is powered and asked to be; the history
// restarts when it is not, after an invalid reading and after each clear.
// The quantisation allowance [counts per interval]. It was 12 while the read time was the tick's
// wake: the RT clock's jitter between the wake and the read (in the sim, the arm's state is that
// of its last 1 ms step) made false velocity changes, and 4 latched integ_puma_link_lift in 5 of 6
// runs. With the joints' sample time (board::Platform::puma_sample_ns), at 4: puma_lift on the RT
// clock peaks at 0.22-0.37 of the bound in 10 runs at a load average of 4-8 on 2 cores, and
// integ_puma_link_lift passed 7 of 7 (one in a make test at a load average of 8-10).
inline constexpr double kPumaResponseCounts = 4.0;
struct PumaResponseWatch {
  control::puma::Vec6 q1 = control::puma::Vec6::Zero(), q2 = control::puma::Vec6::Zero();
  std::uint64_t ns1 = 0, ns2 = 0;
  unsigned readings = 0;  // consecutive usable readings held (0..2)
  std::uint32_t clears_seen = 0;
  double max_ratio = 0.0;  // the largest |dv| / bound seen (1: trips)
  Counter jumps{};
};
// True when it reported the fault now. The model's terms of q from the period's memo (the loop's).
bool watch_puma_response(PumaResponseWatch& w, const control::puma::Vec6& q, std::uint64_t read_ns, bool armed,
                         Supervisor& sup, control::puma::JointMemo& memo);

// PUMA torque residual (reported as fault 15, "PUMA response": the wire's fault bit sets are 16 bits
// wide, protocol.cpp): every torque command checked against the joints' response by
// a generalized-momentum observer (De Luca and Mattone) on the abbreviated model, discrete at the
// joint readings. With p = M(q) qd, the arm obeys dp/dt = tau + tau_ext + C^T qd - g - F(qd); the
// residual r estimates the torque the arm feels that the command and the model do not explain:
//   r_k = r_{k-1} + (1 - exp(-K_O dt)) (e_k - r_{k-1}),
//   e_k = [p_b - p_a - (M_b - M_a) qd_bar] / dt + C(q_k, qd_bar) qd_bar + g(q_k) + F(qd_bar) - tau_bar - tau_ext,
// over the interval between the midpoints a, b of the two read intervals around reading q_k
// (qd over each interval: the difference of its readings over their measured times; M at its
// midpoint as the mean of M at its two readings, O(dq^2) off M of the midpoint's q; C^T qd =
// Mdot qd - C qd, Mdot from M's change), tau_bar the written torques over it (each one holds
// until the next write), tau_ext = J(q_k)^T [R06 R_6s f; R06 R_6s m] of the wrist
// F/T reading (the hand's pull), F the controller's friction model. Evaluated as
// p_b - p_a - (M_b - M_a) qd_bar = (M_a + M_b) (qd_b - qd_a) / 2 (qd_bar the mean of the two), and
// tau_ext,i = z_i . (m0 + (p6 - p_i) x f0) (J's column i: [z_i x (p6 - p_i); z_i]). e is the first-order filter's
// input: a torque that is not what was written (a DAC that ignores its writes, a dead amplifier, a
// frozen or wrong encoder on a driven joint) shows in r with the time constant 1/K_O. Over
// kPumaResidualNm[j] on any joint: reported. Watched while the arm is powered and was asked to
// be and the F/T reading is valid (else the hand's wrench is unknown); the history restarts when
// it is not, after an invalid joint reading, after each clear and after each report.
inline constexpr double kPumaResidualGainPerS = 20.0;  // K_O
inline constexpr double kPumaResidualFrictionRampRadS = 0.05;  // the friction model's Coulomb ramp
// The threshold per joint [N m] (docs/safety.md: the largest |r| every shipped nominal scenario
// reaches, measured through the image in lockstep, with margin).
inline constexpr std::array<double, 6> kPumaResidualNm{50.0, 35.0, 15.0, 3.0, 3.0, 1.5};
struct PumaResidualWatch {
  control::puma::Vec6 q1 = control::puma::Vec6::Zero();  // the last reading (its model terms: the memo's)
  control::puma::Vec6 v_a = control::puma::Vec6::Zero();  // qd over the last interval
  control::puma::Vec6 tau_a = control::puma::Vec6::Zero();  // the torque written over it
  control::puma::Vec6 ext1 = control::puma::Vec6::Zero();  // tau_ext at the last reading
  // 2 M_a, the sum of M at the last interval's ends, in m2[m2_a_slot]; this interval's 2 M_b goes
  // into the other slot and becomes the next 2 M_a.
  control::puma::Mat6 m2[2] = {control::puma::Mat6::Zero(), control::puma::Mat6::Zero()};
  unsigned m2_a_slot = 0;
  control::puma::Vec6 r = control::puma::Vec6::Zero();     // the residual [N m]
  std::uint64_t ns1 = 0, dt_a_ns = 0;
  double gain_dt_s = 0.0, gain = 0.0;  // the filter's 1 - exp(-K_O dt) of the last dt (0: none yet)
  unsigned readings = 0;  // 0: none, 1: q1, 2: also the last interval, 3: r running
  std::uint32_t clears_seen = 0;
  control::puma::Vec6 peak_nm = control::puma::Vec6::Zero();  // the largest |r| per joint seen
  Counter trips{};
};
// tau_written: the torques written at the previous reading (held since; clamped here to the rig's
// limits as the rig I/O writes them); ft, ft_valid: the wrist F/T reading taken with q; R_6s: the
// sensor's axes in frame 6. True when it reported the fault now. q's frames and model terms from
// the period's memo (the loop's), the last reading's from its other entry (JointMemo::also).
bool watch_puma_residual(PumaResidualWatch& w, const control::puma::Vec6& q, std::uint64_t read_ns,
                         const control::puma::Vec6& tau_written, const std::array<double, 6>& ft, bool ft_valid,
                         const control::puma::Mat3& R_6s, bool armed, Supervisor& sup, control::puma::JointMemo& memo);

// PUMA encoder against its joint's potentiometer (also fault 15, "PUMA response"): the redundant
// position sensing real arms use (the dVRK checks |pot - encoder| with a distance and a latency). A
// frozen, slipped or miscounted encoder on a joint nothing drives is invisible to the model-based
// checks above; its pot still reads where the joint is. Each PUMA read converts one joint's pot
// (round-robin: each joint every 6 reads, 18 ms; RigIo::read_puma), and the glue compares it with
// the encoder's angle of the same read through rig.hpp's pot line: over kPumaPotToleranceV on
// kPumaPotReadings readings of that joint in a row, reported. The tolerance covers the pot's noise
// (kPumaPotNoiseV per conversion, 3 averaged: 5.8 mV rms), the 12-bit step (4.9 mV) and the lag
// between the encoder read and the conversions (<= 30 us of bus time at the rig's top joint speed
// 4 rad/s: 0.3 mV), against the largest |pot - encoder| of every shipped nominal scenario in
// lockstep (docs/safety.md), with margin. Watched while the arm is powered and was asked to be; an
// uncalibrated arm (its encoders preset to 0 at init) gives no pot readings. The streaks restart
// after each clear and after each report. Detection: the reading that crosses the tolerance and
// the next kPumaPotReadings - 1 of that joint, 36-54 ms after the disagreement passes it. The
// pot's own failure (a conversion that timed out: counted as a read error by the rig I/O) on
// kPumaPotReadings PUMA reads in a row reports kDriverError (7-9 ms; the safety monitor's
// 3-ticks-in-a-row rule cannot see a read that runs every third tick), whatever the arm's power.
inline constexpr double kPumaPotToleranceV = 0.06;
inline constexpr unsigned kPumaPotReadings = 3;
struct PumaPotWatch {
  std::array<std::uint8_t, 6> over{};  // readings of each joint in a row over the tolerance
  std::uint32_t clears_seen = 0;
  std::array<double, 6> peak_v{};     // the largest |pot - encoder's pot volts| per joint seen
  Counter mismatches{};               // readings over the tolerance (app counter puma_pot_mismatches)
  Counter trips{};
  std::uint8_t failed = 0;            // failed pot readings in a row
};
// q: the encoders' joint angles; pot_joint, pot_v: this read's pot (SensorFrame::kNoPot: none);
// pot_failed: its conversion failed. True when it reported a fault now.
bool watch_puma_pot(PumaPotWatch& w, const control::puma::Vec6& q, std::uint8_t pot_joint, double pot_v,
                    bool pot_failed, bool armed, Supervisor& sup);

struct PumaApp {
  control::puma::PumaLoop loop{};
  PumaMode mode = PumaMode::kStart;
  std::uint64_t last_ns = 0;
  bool have_last = false;
  bool configured = false;    // the rig's torque and speed limits applied
  std::uint8_t ft_bad_streak = 0;
  control::puma::PumaLoopOutput last{};
  control::puma::Vec3 tool_pos_m = control::puma::Vec3::Zero();  // frame 6 origin, base frame
  Counter kin_faults{}, ft_faults{}, overspeed_faults{}, limit_faults{}, saturations{};
  Counter scene_masses{}, masses_raised{}, speeds_capped{};
  // Arm power watch: the power came on since we asked for it, and TRC004 status reads in a row
  // that say it is off since (kPumaPowerLost at the rig's count; then kBraked until the reset).
  bool power_seen_on = false;
  std::uint32_t power_off_streak = 0;
  Counter power_off_reads{};
  PumaResponseWatch response{};
  PumaResidualWatch residual{};
  PumaPotWatch pot{};

  // The admittance without a scene mass (capped by the rig's tool speed limit). New parameters
  // apply at once; walls are measured from the engage position.
  void configure(const control::puma::AdmittanceConfig& cfg);
  control::puma::AdmittanceConfig base{};
  std::uint32_t scene_generation = 0;
  bool scene_followed = false;

  // Trajectory mode (Fig. 2-14): ACTIVE tracks the circle from the pose at activation instead of
  // the admittance; tracking_error_m is |tool - circle target| at each control step.
  bool circle_mode = false;
  control::puma::CircleTrajectory circle{};
  double tracking_error_m = 0.0;
  // The error's statistics from kCircleSettleS into the circle on (the ramp and the start
  // transient are over): what the image's --puma-circle reports at exit.
  static constexpr double kCircleSettleS = 1.5;
  double circle_sq_sum_m2 = 0.0, circle_max_m = 0.0;
  std::uint64_t circle_samples = 0;
  double circle_rms_m() const {
    return circle_samples ? std::sqrt(circle_sq_sum_m2 / static_cast<double>(circle_samples)) : 0.0;
  }
};

// The admittance a scene's mass primitive asks for, within the rig's limits: mass at least
// kMinAdmittanceMassKg (admission refuses less; an overriding test scene is raised to it), the
// speed limit capped per axis by the rig's tool speed, the wall normal normalised.
control::puma::AdmittanceConfig admittance_for_mass(const control::MassParams& m,
                                                    const control::puma::AdmittanceConfig& base, bool* mass_raised,
                                                    bool* speed_capped);
// Called every control_puma with the haptics' active scene (nullptr: none) and its generation:
// a new scene's mass (or, without one, the base) becomes the admittance; while engaged the
// virtual object restarts from the current target with its velocity, the F/T bias kept.
void puma_follow_scene(PumaApp& p, const control::Scene* scene, std::uint32_t generation);

// control_puma's body. now_ns: the tick's deadline (dt from the previous call).
void puma_control(PumaApp& p, const SensorFrame& s, Supervisor& sup, ActuatorFrame& a, std::uint64_t now_ns);
// Called by supervise after it replaced the outputs with the safe ones: puts the PUMA's hold
// torque back (a zero torque would let the arm fall).
// Braked instead (zero torque, arm power off) while a latched cause's fault-table row says so.
void puma_safe_stop(PumaApp& p, const SensorFrame& s, const Supervisor& sup, ActuatorFrame& a);

}  // namespace exo::app
