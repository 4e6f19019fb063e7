// The whole plant behind the emulated cards: finger and hand, coil and amplifier, exoskeleton,
// the two PSDs, the PUMA 560 with the hand on its grip, the wrist F/T sensor, and the faults a
// scenario injects. SI units inside; the wiring to card channels and the scale factors are the
// rig's (firmware/rig/rig.hpp), so the firmware's conversions invert exactly what the
// plant produces.
//
// Coordinates: the finger moves on the arc about the proximal knuckle (the exoskeleton's
// virtual pivot, section 2.2.2); finger_pos_m is arc length at the coil radius from the home
// pose. The yoke sits on the same arc at radius coil_radius_m, so the proximal PSD sees
// finger_pos_m - coil_radius_m * (theta1 - 60 deg). The distal joint is the same with the distal
// finger segment and theta2. The coil force acts along the arc; its reaction acts on the yoke.
//
// One kinematic chain (Fig. 2-13): world <- PUMA joints <- frame 6 (flange; the F/T sensor and
// the grip at its origin) <- the exoskeleton's base (ExoMount, [A] in rig.hpp) <- its linkage and
// the magnets. The hand is one body with the grip: the palm holds it, so the knuckle (the finger's
// base) moves with frame 6 and the finger flexes on top (finger_pos_m is relative to the hand).
// Forces on the arm: the user's arm pulls the grip (HandParams); the finger's muscles push the
// finger and their reaction pushes the palm, so the F/T sensor measures it; the coil pushes the
// finger and its reaction reaches the flange through the linkage (not through the sensor). The
// exoskeleton's 1.3 kg is link 6's payload (puma_params.hpp). In the finger's equation the hand's
// acceleration along the arc enters as the inertial force -m a. Neglected: the linkage's own
// inertia reaction on the flange (4e-4 kg m^2) and the change of the exoskeleton's gravity
// torques with the flange's orientation (eq. 2.4-2.5 assume the home orientation).
#pragma once
#include <array>
#include <cstdint>

#include "boards/sim/plant/coil.hpp"
#include "boards/sim/plant/exo.hpp"
#include "boards/sim/plant/finger.hpp"
#include "boards/sim/plant/intent.hpp"
#include "boards/sim/plant/psd.hpp"
#include "boards/sim/plant/puma.hpp"
#include "boards/sim/plant/rng.hpp"
#include "boards/sim/plant/sincos.hpp"

namespace exo::sim {

// Faults a scenario can inject. Bit numbers are the plant log's fault_injected column.
enum class InjectedFault : std::uint8_t {
  kEncoderGlitch = 0,  // an encoder count jumps (the counter gains `counts` edges)
  kAdcNoConvert = 1,   // the AT-MIO-16 never raises conversion-available
  kPsdSaturation = 2,  // a PSD output sits at the rail
  kDacIgnored = 3,     // writes to a DAC channel are dropped (it holds its last value)
  kFtStuck = 4,        // the F/T controller keeps answering with one frozen sample
  kLinkSilence = 5,    // the host link carries nothing
  kArmPowerLoss = 6,   // the arm's power drops (e-stop pressed): TRC004 POWER_ON off, brakes on
  kMotorReversed = 7,  // an exoskeleton motor's leads swapped: its amplifier drives it the other way
  kEncoderFrozen = 8,  // an encoder's count stops (it keeps the count it had at the onset)
  kAdcStuck = 9,       // an AT-MIO-16 input channel keeps the value it read at the onset
  kCount = 10,
};
const char* to_string(InjectedFault f);

enum class Card : std::uint8_t { kNone, kMio, kAo, kEnc, kTrc, kFt };

struct FaultSpec {
  InjectedFault kind = InjectedFault::kCount;
  double t_s = 0.0;
  double duration_s = 0.0;  // 0: until the end
  Card card = Card::kNone;
  unsigned channel = 0;
  std::int32_t counts = 0;  // encoder glitch size
  bool ft_no_ready = false; // F/T stuck: true = never raises ready, false = one frozen sample
};

// What the emulators consult, refreshed at every plant step from the fault schedule.
struct ActiveFaults {
  std::uint32_t bits = 0;                  // InjectedFault bits active now
  std::uint32_t psd_saturated_mask = 0;
  std::uint32_t ao_ignored_mask = 0;       // AT-AO-10 channels
  std::uint32_t trc_ignored_mask = 0;      // TRC004 DAC joints
  std::uint32_t motor_reversed_mask = 0;   // exoskeleton joints
  std::uint32_t exo_frozen_mask = 0;       // exoskeleton encoders held (kEncoderFrozen, card kEnc)
  std::uint32_t puma_frozen_mask = 0;      // TRC004 counters held (kEncoderFrozen, card kTrc)
  std::uint32_t mio_stuck_mask = 0;        // AT-MIO-16 input channels held (kAdcStuck)
  std::array<std::int64_t, 2> exo_glitch_edges{};
  std::array<std::int64_t, 6> puma_glitch_counts{};
  bool ft_no_ready = false;
  bool has(InjectedFault f) const { return (bits >> static_cast<unsigned>(f)) & 1u; }
};

// The operator's hand on the grip, per base axis x, y, z: F = K (p0 + intent - p) - B v - M a,
// a mass-spring-damper (Kazerooni and Her's arm impedance, section 3.1). A scenario may give each
// field as one number (every axis) or [x, y, z].
struct HandParams {
  std::array<double, 3> stiffness_npm{300.0, 300.0, 300.0};  // [A] (Tsuji et al.: a few hundred N/m)
  std::array<double, 3> damping_nspm{15.0, 15.0, 15.0};      // [A]
  // [A] 0: a massless hand (every scenario before the impedance identification of Fig. 3-6).
  // The hand's inertia force uses the grip's acceleration over the previous arm step (1 ms
  // late; stable while the mass stays well below the arm's own at the tool).
  std::array<double, 3> mass_kg{0.0, 0.0, 0.0};
};

// The exoskeleton's frame E in frame 6: origin at the knuckle, x_E along the finger at home,
// y_E the flexion-up direction at home, z_E the flexion axis (rig.hpp).
struct ExoMount {
  V3 knuckle_in_6_m{rig::kExoKnuckleInFrame6M[0], rig::kExoKnuckleInFrame6M[1], rig::kExoKnuckleInFrame6M[2]};
  std::array<double, 9> rot_6e = rig::kExoMountRot6E;  // row-major
};

struct PlantParams {
  double step_s = 1e-4;             // 10 kHz: finger, coil, exoskeleton, sensors
  // The PUMA's own step, a whole number of plant steps (1 kHz: the arm's bandwidth is a few Hz,
  // the finger's ~8 Hz with a 0.14 ms coil). docs/sim.md gives the error each step adds.
  double arm_step_s = 1e-3;
  // The flange's pose and Jacobians from the arm's kinematics every flange_every arm steps; in
  // between the pose moved on by the held Jacobian times the joints' motion since, the rotation
  // and the Jacobians held (1: every arm step). docs/sim.md gives what it moves.
  unsigned flange_every = 2;
  double coil_radius_m = rig::kExoCoilRadiusM;  // knuckle to coil centre: the arc of finger_pos_m
  double distal_radius_m = 0.03;    // [A] distal pivot to the distal PSD's light source
  double ft_noise_counts = 0.3;     // [A] F/T noise, counts rms
  double monitor_noise_v = 1e-3;    // [A] coil current monitor noise
  // Physiological tremor: band-limited noise force on the finger, low-passed white noise
  // (8-12 Hz tremor of a few tens of um at the fingertip) [A].
  double tremor_force_n = 0.003;    // rms
  double tremor_hz = 10.0;          // low-pass corner
  ExoMount mount{};
};

class Plant {
 public:
  static constexpr std::size_t kMaxFaults = 16;

  PlantParams p{};
  Finger finger{};      // proximal: carries the coil
  Finger distal{};      // distal segment (its own PSD), no actuator
  Coil coil{};
  std::array<Psd, 2> psd{};
  Exo exo{};
  Puma puma{};
  HandParams hand{};
  Rng rng{1};         // sensor noise (PSDs, monitor, F/T)
  Rng tremor_rng{2};  // the hand's tremor: its own stream, so sensor reads do not change it
  Rng pot_rng{3};     // the PUMA pots' noise: its own stream, so pot reads change no other noise

  IntentScript<1> finger_intent{};
  IntentScript<1> distal_intent{};
  IntentScript<3> hand_intent{};  // grip offset from the start position, base frame [m]

  std::array<FaultSpec, kMaxFaults> faults{};
  std::size_t fault_count = 0;
  ActiveFaults active{};
  std::uint32_t injected_ever = 0;  // every fault bit that has been active so far

  // Sets the start state (call after parameters are final): exoskeleton at home, finger aligned.
  void reset(std::uint64_t seed);
  void step();  // one step of p.step_s with the inputs held
  void steps(std::uint64_t n);  // n of them: what n calls of step() do
  double time_s() const { return t_s_; }
  // Plant steps since the arm's last step: the arm's state (what the encoders show) is that old.
  unsigned steps_since_arm_step() const { return arm_sub_; }

  // ---- inputs (written by the DAC emulators; held between writes)
  void set_ao_volts(unsigned channel, double v);
  void set_puma_dac(unsigned joint, std::uint16_t code);
  void set_arm_power(bool on) { arm_power_ = on; }
  bool arm_power() const { return arm_power_; }

  // ---- sensors (read by the ADC / counter emulators)
  double mio_volts(unsigned channel);                  // AT-MIO-16 input channel (PSDs, coil monitor)
  std::int64_t exo_encoder_edges(unsigned ch) const;   // x4 edges since home, glitches included
  std::int64_t puma_encoder_counts(unsigned j) const;  // raw TRC004 count (before 16-bit wrap)
  void puma_encoder_counts_all(std::array<std::int64_t, 6>& counts) const;  // the six at once
  // Joint j's potentiometer (TRC004 ADC channel j) for one conversion: the arm's true angle of its
  // last step through rig.hpp's pot line, plus kPumaPotNoiseV rms. A frozen encoder leaves it alone.
  double puma_pot_volts(unsigned j);
  std::array<double, 6> ft_reading();                  // what the F/T sensor measures (N, N m, sensor frame)

  // ---- truth, for the plant log and the tests
  double coil_current_cmd_a() const { return coil_cmd_a_; }
  double coil_force_n() const { return coil_force_n_; }
  std::array<double, 2> psd_error_m() const;
  std::array<double, 2> exo_dac_v() const { return exo_v_; }
  Vec6 puma_torque_cmd_nm() const { return puma_tau_cmd_; }
  V3 grip_force_n() const { return grip_force_; }
  std::array<double, 6> ft_truth() const;
  Vec6 puma_torque_applied_nm() const { return applied_tau_; }
  // The chain's truth in the base frame (as of the last step): the coil centre, the yoke centre,
  // and the finger along the rendered axis: the arc's home tangent at the start pose, measured
  // from the coil's home position then (the firmware's default scene frame, docs/control.md).
  // The flange is the arm's state of its last step (the arm steps every arm_step_s).
  V3 finger_world_m() const;
  V3 yoke_world_m() const;
  V3 axis_world() const { return axis_w_; }
  V3 axis_origin_world_m() const { return origin_w_; }
  double finger_axis_m() const;
  // The point at arc length arc_m (from home, at the coil radius) of the exoskeleton frame in the
  // base frame for the flange pose of the arm's last step, and the arc's unit tangent there.
  void chain_point(double arc_m, V3& point, V3& tangent) const;

  double ao_volts(unsigned channel) const { return channel < ao_v_.size() ? ao_v_[channel] : 0.0; }

 private:
  // chain_point from the arc angle's sin and cos.
  void arc_point(SinCos t, V3& point, V3& tangent) const;  // inline (plant.cpp)
  // One step after steps() has checked the flange and the coefficients (apply_faults after it
  // when faults are scheduled or in force; the tremor's noise scaled by tremor_scale if on).
  // in: the finger's and the distal segment's intents at this step's time; fast_step leaves
  // them at the next step's.
  struct FastIntents {
    IntentScript<1>::Sample finger, distal;
  };
  // The two scripts' runs over the call's step times (IntentScript::run).
  struct FastRuns {
    IntentScript<1>::Run finger, distal;
  };
  // The samples the last call's last step took at the time it ended on (t_s_ since), for the next
  // call's first step while the time and both scripts are the same (their stamps).
  struct CarriedIntents {
    FastIntents in{};
    std::uint64_t t_bits = 0, finger_stamp = 0, distal_stamp = 0;
    bool valid = false;
  };
  CarriedIntents carried_{};
  void fast_step(bool any_faults, bool tremor_on, double tremor_scale, const FastRuns& runs, FastIntents& in);
  void update_faults();  // the faults in force from the schedule: apply_faults() when any may be
  void apply_faults();
  void clear_psd_flags();
  // The exoskeleton motors' amplifier inputs: the DAC volts, a reversed motor's negated (its
  // leads drive it the other way).
  std::array<double, 2> exo_motor_v() const;
  double t_s_ = 0.0;
  std::int64_t steps_ = 0;  // signed: one instruction to double on x86-64 (exact below 2^53)
  double tremor_n_ = 0.0;
  double tremor_for_hz_ = -1.0, tremor_for_dt_ = -1.0, tremor_a_ = 0.0, tremor_b_ = 0.0;
  std::array<double, 10> ao_v_{};
  std::array<double, 2> exo_v_{};
  double coil_cmd_a_ = 0.0;
  double coil_force_n_ = 0.0;
  Vec6 puma_tau_cmd_{};
  bool arm_power_ = false;
  V3 grip_start_{};
  V3 grip_force_{};
  V3 grip_vel_prev_{};  // the grip's velocity one step ago: the hand's acceleration
  bool ft_stepped_ = false;  // ft_truth() is of the last step's state once there is one
  std::array<double, 6> ft_frozen_{};
  // What a frozen encoder or stuck ADC channel keeps showing: its value at the onset.
  std::array<std::int64_t, 2> exo_frozen_edges_{};
  std::array<std::int64_t, 6> puma_frozen_counts_{};
  // puma_encoder_counts_all's live counts (no fault) of the joint angles counts_q_; refresh_counts
  // recomputes them, fill_counts gives them with the faults in force.
  void refresh_counts(std::array<std::int64_t, 6>& counts) const;
  void fill_counts(std::array<std::int64_t, 6>& counts) const;
  mutable Vec6 counts_q_{};
  mutable std::array<std::int64_t, 6> live_counts_{};
  mutable bool counts_valid_ = false;
  std::array<double, 16> mio_stuck_v_{};
  double mio_live_volts(unsigned channel);
  double psd_error_of_m(unsigned i) const;  // psd_error_m()[i] alone (plant.cpp only)
  Vec6 applied_tau_{};
  std::array<double, 6> ft_reading_live();
  V3 axis_w_{0, 0, 1}, origin_w_{};
  V3 base_vel_prev_{};  // velocity of the hand-fixed point under the coil (the finger's inertial force)
  bool have_base_vel_ = false;

  // The arm on its own step (arm_step_s): its state, the flange and what the fast steps take from
  // it are held between its steps; the forces the fast steps put on the flange are summed into
  // its next step (same impulse). refresh_flange() runs once per arm state.
  void refresh_flange();
  // refresh_flange between the kinematics' evaluations: the pose extrapolated, the rest as there.
  void advance_flange();
  void flange_motion(double dt_arm);  // refresh_flange's arcs, velocities and the hand's pull
  void step_arm();
  unsigned flange_age_ = 0;  // arm steps since the flange's kinematics
  Vec6 kin_q_{};             // the joint angles of the flange's kinematics
  V3 kin_p6_{};              // p6_ there
  unsigned arm_every_ = 10;  // plant steps per arm step
  unsigned arm_sub_ = 0;     // plant steps since the last arm step
  bool flange_valid_ = false;
  Vec6 flange_q_{}, flange_qd_{};  // the arm state the flange below is of
  V3 p6_{};
  double R6_[9]{}, Jv_[18]{}, Jw_[18]{};
  D2 jv_xy_[6]{}, jw_xy_[6]{};  // the Jacobians' x and y rows by column (flange_motion's pairs)
  double R6E_[9]{};     // R6 times the exoskeleton mount's rotation: frame E in the base frame (x, y columns)
  void flange_frames();  // R6E_ and knuckle_r_ from R6_ (after each puma.wrist into p6_, R6_)
  V3 coil_t_{};         // the arc's tangent at the coil (held over the arm's step)
  V3 knuckle_r_{};      // knuckle - flange origin, base frame
  V3 yoke_r_{};         // yoke - flange origin, base frame
  double base_acc_ = 0.0;  // the hand's acceleration along the arc under the coil (previous arm step)
  double muscle_n_ = 0.0;  // the muscles' push of the current step (its reaction on the palm)
  std::array<double, 2> exo_gravity_nm_{};  // eq. 2.4-2.5 at the start of the arm's step (held)
  double sum_muscle_n_ = 0.0, sum_coil_n_ = 0.0;  // over the plant steps since the last arm step
};

}  // namespace exo::sim
