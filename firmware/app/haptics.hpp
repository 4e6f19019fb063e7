// The haptics glue the app owns: the estimate / render / control_haptics task bodies and the
// scene slot.
//
// estimate: finger position along the rendered axis (eq. 5.1: PUMA + exoskeleton + PSD error, in
//   the world frame) and its velocity (backward difference + 5 Hz Tustin, the estimate the
//   stability analysis models).
// render: the active scene's force on the finger (sum of its coil primitives), then the passivity
//   guard; the mass primitive is not rendered here: the PUMA glue makes it the arm's admittance
//   (puma_follow_scene, firmware/app/puma.hpp).
// control: force -> coil current (clamped 9.4 N / 5 A, slew-limited, zero out of the field) into
//   ActuatorFrame::coil_current_a; PSD tracking PD + gravity compensation into exo_torque_nm.
//
// Scene slot (double-buffered): offer() validates and admits a scene into the idle slot; it is
// installed at the next tick boundary (tick_boundary(), from on_tick_start); until then the old
// scene runs. A refused scene never touches either slot.
//
// The rendered axis is a line fixed in the world (the PUMA's base frame): by default the finger's
// flexion-up direction (the tangent of the coil's arc about the proximal knuckle, section 2.2.2)
// at the home pose when the PUMA is first read, measured from the coil's home position then;
// at the working pose it is the dissertation's vertical y (Fig. 5-5). Eq. 5.1 in that frame:
//   y_puma = a . (p6 + R6 c_home) - y0      the flange carrying the yoke's home point
//   y_exo  = a . R6 (c(theta1) - c_home)    the linkage: the yoke on its arc about the knuckle
//   e_PSD  = (a . R6 t(theta1)) e           the measured coil-to-yoke error, along the arc
// with (p6, R6) the measured forward kinematics of the flange, c the yoke's position in frame 6
// (the mounting transform, HapticsConfig) and t the arc's tangent. docs/control.md draws it.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>

#include "firmware/app/signals.hpp"
#include "firmware/app/supervisor.hpp"
#include "firmware/app/telemetry.hpp"
#include "firmware/control/admission.hpp"
#include "firmware/control/coil.hpp"
#include "firmware/control/environments.hpp"
#include "firmware/control/exo.hpp"
#include "firmware/control/filters.hpp"
#include "firmware/control/force_test.hpp"
#include "firmware/control/passivity.hpp"
#include "firmware/control/scene.hpp"
#include "firmware/core/same_bits.hpp"

namespace exo::app {

// The flange pose from the PUMA's measured joints (forward kinematics), base frame.
struct FlangePose {
  std::array<double, 3> p_m{};
  std::array<double, 9> rot{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major R6
};

struct HapticsConfig {
  double dt_s = 1e-3;
  double finger_filter_hz = 5.0;  // finger velocity estimate [D 2.2.4]; the admission models it
  // The PUMA term of eq. 5.1 is read every third tick, in encoder-count steps (~30 um at the tool);
  // each step would kick a stiff contact, and a low-pass lags (5 ms at 30 Hz: 1 mm at 0.2 m/s).
  // An alpha-beta tracker runs it at every tick instead: it predicts with the term's velocity and
  // corrects by these gains at each reading, so a constant speed is followed without lag.
  double puma_track_alpha = 0.25;
  double puma_track_beta = 0.03;
  double coil_radius_m = 0.05;    // knuckle to coil centre (firmware/rig/exo_geometry.hpp)
  double exo_home_rad = 1.0471975511965976;  // theta1 at the home pose (rig.hpp)
  // The exoskeleton's mounting on the flange (rig.hpp): the knuckle in frame 6, and R_6E (x_E
  // along the finger at home, y_E its flexion-up direction, z_E the flexion axis).
  std::array<double, 3> knuckle_in_6_m{};
  std::array<double, 9> mount_rot_6e{1, 0, 0, 0, 1, 0, 0, 0, 1};
  control::CoilParams coil{};
  control::ExoTrackingParams exo{};
  control::PassivityParams passivity{};
  control::AdmissionConfig admission{};
  bool allow_admission_override = false;  // the sim's test scenarios only (their scene file's admission_override)
};

// One primitive, instantiated for rendering.
struct RenderPrimitive {
  control::PrimitiveKind kind = control::PrimitiveKind::kWall;
  control::Wall<double> wall{};
  control::Button<double> button{};
  control::Yoyo<double> yoyo{};
  control::VirtualMass<double> mass{};
  control::Clay<double> clay{};  // also a streamed wall's (infinite yield: elastic only)
  bool streamed = false;          // set_surface moves it (clay, or a wall marked streamed)
};

struct SceneSlot {
  control::Scene scene{};
  std::array<RenderPrimitive, control::kMaxPrimitives> prims{};
  bool valid = false;
};

struct HapticsCounters {
  Counter scenes_installed, scenes_refused, overrides_used, force_clamped, out_of_field_ticks, passivity_active_ticks,
      surface_updates, surface_stale, puma_rereferenced;
};

class Haptics {
 public:
  // Not in a task: builds the admission table (~9 ms here: 48 limits, each from its neighbour's).
  void init(const HapticsConfig& cfg);

  // The interval since the previous tick as the executive measured it (wake to wake: a skipped
  // slot makes it 2 ms), set before the tick's tasks (on_tick_start). The laws' differences and
  // their damping use it: the finger velocity, the PUMA term's prediction, the passivity guard,
  // the exoskeleton tracker's rates, the clay's stream age, the force test's clock. Clamped to
  // [kMinTickDtS, kMaxTickDtS]: a shorter interval (a late tick followed by an on-time one) would
  // only amplify the sensors' noise, and a longer one is a stall the supervisor has already
  // latched (5 ms, docs/safety.md). The virtual dynamics (yo-yo, PUMA admittance mass) and the
  // coil's slew step keep the period: they integrate the scene's own time.
  static constexpr double kMinTickDtS = 0.25e-3;
  static constexpr double kMaxTickDtS = 10e-3;
  // 0: none measured (the first tick): the period. The reciprocal for the laws' differences is
  // formed only when the interval changed.
  void set_tick_dt(double dt_s) {
    const double d = !(dt_s > 0.0) ? cfg_.dt_s : std::min(std::max(dt_s, kMinTickDtS), kMaxTickDtS);  // 0, NaN: the period
    if (!same_bits(d, dt_.s)) dt_ = control::SampleInterval::of(d);
  }
  double tick_dt_s() const { return dt_.s; }

  // Task bodies. active: the supervisor is ACTIVE (otherwise outputs rest and states reset).
  // flange: the flange pose of a PUMA reading that arrived this tick (nullptr: none; the PUMA
  // term runs on its tracker's prediction). The first one fixes the default world frame.
  // theta1_trig: (cos, sin) of s.exo_theta_rad[0] (ExoModel::cos_sin: the app's gravity memo's).
  void estimate(const SensorFrame& s, const FlangePose* flange, const control::CosSin<double>& theta1_trig);
  void render(bool active);
  // track: the exoskeleton follows the finger (READY and ACTIVE); active: the coil renders.
  // exo_gravity_nm: eq. 2.4-2.5 at s.exo_theta_rad, evaluated by the caller (the app's, of
  // rig::kExoGeometry, once per tick for the tracker and the supervisor's drive model).
  void control(const SensorFrame& s, ActuatorFrame& a, bool active, bool track,
               const std::array<double, 2>& exo_gravity_nm);

  // Not in a task (reads and parses a file, allocates): the start-up scene, installed at once.
  // false with a message naming file, line and field (or the admission limit) on err.
  bool load_scene_file(const char* path, std::FILE* err);

  // Scene slot. source: where the scene came from; only the sim board's own scenario file
  // (kScenarioFile, on an image with allow_admission_override) may skip admission.
  enum class SceneSource : std::uint8_t { kHost, kScenarioFile };
  control::SceneError offer(const control::Scene& s, SceneSource source = SceneSource::kHost);
  void tick_boundary() {
    if (pending_) install_pending();
  }
  bool has_scene() const { return slots_[active_].valid; }
  const control::Scene& active_scene() const { return slots_[active_].scene; }
  std::uint32_t scene_generation() const { return generation_; }

  // The surface stream (from the link) moves the streamable primitives: every clay, and every
  // wall marked `streamed`; a stale stream holds, then fades their force (ClayParams).
  void set_surface(double pos_m, double vel_mps, std::uint16_t seq, std::uint64_t tick_ns);
  void surface_stale();

  // For the supervisor (read and cleared by take_refusal()).
  bool take_refusal() {
    const bool r = refusal_pending_;
    refusal_pending_ = false;
    return r;
  }
  bool passivity_tripped() const { return guard_.tripped(); }

  void fill_telemetry(TelemetrySample& t) const;
  const HapticsCounters& counters() const { return counters_; }
  double finger_pos_m() const { return finger_pos_m_; }
  // Eq. 5.1's terms (telemetry): y_puma + y_exo + e_psd = finger_pos_m.
  double y_puma_m() const { return y_puma_m_; }
  double y_exo_m() const { return y_exo_m_; }
  double e_psd_m() const { return e_psd_m_; }
  bool world_frame_set() const { return have_frame_; }
  const std::array<double, 3>& axis() const { return axis_; }
  double finger_vel_mps() const { return finger_vel_mps_; }
  double force_cmd_n() const { return force_n_; }
  double coil_current_cmd_a() const { return coil_.current(); }
  const control::AdmissionTable& admission() const { return table_; }
  // Clicks of the active scene's buttons so far (tests, telemetry).
  unsigned button_clicks() const;
  // Commissioning (Fig. 2-2, the image's --coil-test): while ACTIVE the coil renders this signal
  // (time from the activation) instead of the scene, without the passivity guard (the signal is
  // not an environment); the coil command's clamps and slew limit still apply.
  void set_force_test(const control::ForceTestSignal& sig) { force_test_ = sig; }
  // Diagnostics: run without the passivity guard (tests that show what it catches).
  void set_passivity_enabled(bool on) {
    cfg_.passivity.enabled = on;
    guard_.configure(cfg_.passivity);
  }
  // Diagnostics: the deficit that trips the guard (tests of the trip's path to SAFE_STOP: no
  // passive scene of the sim comes near the configured threshold).
  void set_passivity_fault_energy_j(double e_j) {
    cfg_.passivity.fault_energy_j = e_j;
    guard_.configure(cfg_.passivity);
  }

 private:
  void instantiate(SceneSlot& slot) const;
  void reset_dynamics(SceneSlot& slot) const;
  void install_pending();

  HapticsConfig cfg_{};
  control::AdmissionTable table_{};
  SceneSlot slots_[2]{};
  int active_ = 0;
  bool pending_ = false;
  bool refusal_pending_ = false;
  bool was_active_ = false;
  control::ForceTestSignal force_test_{};
  double force_test_t_s_ = 0.0;
  std::uint32_t generation_ = 0;

  void set_frame(const FlangePose& f);
  control::FilteredDifferentiator<double> finger_vel_{};
  control::CoilCommand<double> coil_{};
  control::ExoTracker<double> tracker_{};
  control::PassivityGuard<double> guard_{};
  bool estimate_primed_ = false;
  static constexpr double kPumaJumpM = 0.01;  // 10 mm between two readings (3.3 m/s): not a motion
  // The world frame: the rendered axis a (unit, base frame) and y0, the origin's coordinate on it.
  bool have_frame_ = false;
  std::array<double, 3> axis_{0.0, 0.0, 1.0};
  double y0_m_ = 0.0;
  double puma_offset_m_ = 0.0;  // jumps taken out of the PUMA term (re-referenced readings)
  FlangePose flange_{};         // the last reading's
  control::CosSin<double> home_{1.0, 0.0};  // (cos, sin) of cfg_.exo_home_rad
  // The PUMA term's alpha-beta tracker, and the time since its last reading.
  double puma_hat_m_ = 0.0, puma_rate_mps_ = 0.0;
  double puma_since_read_s_ = 0.0;
  // This tick's measured interval (set_tick_dt) and its reciprocal.
  control::SampleInterval dt_ = control::SampleInterval::of(1e-3);
  double y_puma_m_ = 0.0, y_exo_m_ = 0.0, e_psd_m_ = 0.0;
  double finger_pos_m_ = 0.0;
  double finger_vel_mps_ = 0.0;
  double force_n_ = 0.0;      // after the guard, before the coil clamps
  double surface_pos_m_ = 0.0;
  std::uint16_t stream_seq_ = 0;    // of the last set_surface
  std::uint16_t rendered_seq_ = 0;  // of the sample the last render used (telemetry)
  bool in_field_ = true;
  std::array<double, 2> last_psd_m_{};  // the last in-range PSD errors (control() holds them at a rail)
  HapticsCounters counters_{};
};

}  // namespace exo::app
