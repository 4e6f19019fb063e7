// The app's haptics glue and the safety supervisor: scene slot semantics, rendering into the
// actuator frame, and every monitored cause.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "firmware/app/haptics.hpp"
#include "firmware/app/supervisor.hpp"
#include "firmware/rig/exo_geometry.hpp"
#include "firmware/rig/rig.hpp"

using namespace exo;
using namespace exo::app;
using control::PrimitiveKind;
using control::Scene;

namespace {

Scene wall_scene(const char* name, double k, double b, double pos = -0.01) {
  Scene s;
  control::set_name(s.name, name);
  s.count = 1;
  control::set_name(s.prims[0].name, "w");
  s.prims[0].kind = PrimitiveKind::kWall;
  s.prims[0].wall = control::WallParams{pos, control::Side::kBelow, k, b};
  return s;
}

// Eq. 2.4-2.5 at the frame's joints, as the estimate task gives the tracker and the monitor.
std::array<double, 2> gravity_of(const SensorFrame& s) {
  return control::exo_gravity(rig::kExoGeometry, s.exo_theta_rad[0], s.exo_theta_rad[1]);
}

struct Rig {
  Haptics h;
  SensorFrame s;
  ActuatorFrame a;
  Rig() {
    HapticsConfig c;
    h.init(c);
    s.exo_theta_rad = {c.exo_home_rad, 0.0};
  }
  // One tick with the finger at position x on the rendered axis (via the PSD error).
  void tick(double x, bool active = true, bool track = true) {
    h.tick_boundary();
    s.psd_err_m[0] = x;
    h.estimate(s, nullptr, control::ExoModel<double>::cos_sin(s.exo_theta_rad[0]));
    h.render(active);
    h.control(s, a, active, track, gravity_of(s));
  }
};

}  // namespace

TEST(HapticsGlue, SceneInstalledOnlyAtTickBoundary) {
  Rig r;
  ASSERT_TRUE(r.h.offer(wall_scene("one", 1000.0, 0.0)).ok());
  EXPECT_FALSE(r.h.has_scene());  // staged, not running
  r.tick(-0.012);
  ASSERT_TRUE(r.h.has_scene());
  EXPECT_STREQ(r.h.active_scene().name.data(), "one");
  for (int i = 0; i < 100; ++i) r.tick(-0.012);
  EXPECT_NEAR(r.h.force_cmd_n(), 2.0, 1e-9);  // 1000 N/m * 2 mm
  EXPECT_NEAR(r.a.coil_current_a, 2.0 / 1.88, 1e-9);
  // A second scene: the first keeps running until the boundary.
  ASSERT_TRUE(r.h.offer(wall_scene("two", 2000.0, 0.0)).ok());
  EXPECT_STREQ(r.h.active_scene().name.data(), "one");
  r.tick(-0.012);
  EXPECT_STREQ(r.h.active_scene().name.data(), "two");
  EXPECT_EQ(r.h.scene_generation(), 2u);
}

TEST(HapticsGlue, RefusedSceneLeavesTheRunningOneAndNamesTheField) {
  Rig r;
  ASSERT_TRUE(r.h.offer(wall_scene("ok", 1000.0, 0.0)).ok());
  r.tick(0.0);
  const control::SceneError e = r.h.offer(wall_scene("buzz", 4000.0, 10.0));
  EXPECT_FALSE(e.ok());
  EXPECT_STREQ(e.primitive.data(), "w");
  EXPECT_STREQ(e.field.data(), "k_npm");
  EXPECT_DOUBLE_EQ(e.value, 4000.0);
  EXPECT_LT(e.limit, 4000.0);
  EXPECT_TRUE(r.h.take_refusal());
  EXPECT_FALSE(r.h.take_refusal());
  r.tick(0.0);
  EXPECT_STREQ(r.h.active_scene().name.data(), "ok");
  // Override requested but not enabled in the image: refused.
  Scene o = wall_scene("over", 4000.0, 10.0);
  o.admission_override = true;
  EXPECT_EQ(r.h.offer(o).status, Status::kNoPermission);
}

TEST(HapticsGlue, OverrideWhenTheImageAllowsIt) {
  Haptics h;
  HapticsConfig c;
  c.allow_admission_override = true;
  h.init(c);
  Scene o = wall_scene("over", 4000.0, 10.0);
  EXPECT_FALSE(h.offer(o).ok());
  o.admission_override = true;
  EXPECT_EQ(h.offer(o).status, Status::kNoPermission);  // from the host: never
  EXPECT_TRUE(h.offer(o, Haptics::SceneSource::kScenarioFile).ok());
  EXPECT_EQ(h.counters().overrides_used, 1u);
}

TEST(HapticsGlue, ForceClampedOutOfFieldAndInactive) {
  Rig r;
  ASSERT_TRUE(r.h.offer(wall_scene("w", 2000.0, 0.0)).ok());
  for (int i = 0; i < 50; ++i) r.tick(-0.02);  // 1 cm in: 20 N requested
  EXPECT_NEAR(r.a.coil_current_a, 5.0, 1e-9);    // 9.4 N / 1.88 N/A
  EXPECT_LE(r.a.coil_current_a * 1.88, 9.41);
  r.s.psd_saturated[0] = true;
  r.tick(-0.02);
  EXPECT_DOUBLE_EQ(r.a.coil_current_a, 0.0);
  r.s.psd_saturated[0] = false;
  r.tick(-0.02, false, false);
  EXPECT_DOUBLE_EQ(r.a.coil_current_a, 0.0);
  EXPECT_DOUBLE_EQ(r.a.exo_torque_nm[0], 0.0);
}

// READY: no force on the finger, but the exoskeleton keeps following it (the PSD error drives
// the proximal motor), so that the coil is still in the field when the scene starts.
TEST(HapticsGlue, ReadyTracksTheFingerWithoutRendering) {
  Rig r;
  ASSERT_TRUE(r.h.offer(wall_scene("w", 2000.0, 0.0)).ok());
  for (int i = 0; i < 20; ++i) r.tick(-0.002, false, true);  // 2 mm misalignment, wall penetrated
  EXPECT_DOUBLE_EQ(r.a.coil_current_a, 0.0);
  const double tau_neg = r.a.exo_torque_nm[0];
  EXPECT_NE(tau_neg, 0.0);
  Rig r2;
  ASSERT_TRUE(r2.h.offer(wall_scene("w", 2000.0, 0.0)).ok());
  for (int i = 0; i < 20; ++i) r2.tick(+0.002, false, true);
  EXPECT_DOUBLE_EQ(r2.a.coil_current_a, 0.0);
  // The correction reverses with the misalignment (gravity compensation is common to both).
  EXPECT_GT(std::fabs(r2.a.exo_torque_nm[0] - tau_neg), 1e-6);
}

TEST(HapticsGlue, ClaySurfaceFromTheLink) {
  Rig r;
  Scene s;
  control::set_name(s.name, "clay");
  s.count = 1;
  control::set_name(s.prims[0].name, "c");
  s.prims[0].kind = PrimitiveKind::kClay;
  s.prims[0].clay = control::ClayParams{0.0, control::Side::kBelow, 1000.0, 0.0, 9.0, 0.05, 0.2};
  ASSERT_TRUE(r.h.offer(s).ok());
  r.tick(-0.001);
  r.tick(-0.001);
  EXPECT_NEAR(r.h.force_cmd_n(), 1.0, 1e-6);
  r.h.set_surface(0.002, 0.0, 1, 0);
  r.tick(-0.001);
  EXPECT_NEAR(r.h.force_cmd_n(), 3.0, 1e-6);
}

// The monitor's verdict for one tick: the cause a fresh supervisor latched (kCount: none).
Fault checked(SafetyMonitor& m, const SensorFrame& s, const ActuatorFrame& a, bool active) {
  Supervisor sup;
  sup.init_done();
  m.check(s, a, active, sup, gravity_of(s));
  return sup.first_cause();
}

TEST(Safety, EveryMonitoredCause) {
  SafetyLimits l;
  SafetyMonitor m;
  m.configure(l);
  SensorFrame s;
  ActuatorFrame a;
  // A PUMA read's error (the F/T's, every third slot) in ticks in a row, as when slots were
  // skipped between them: not the driver-error streak's (the PUMA glue has its own watches).
  s.read_errors = 1;
  for (int i = 0; i < 10; ++i) ASSERT_EQ(checked(m, s, a, true), Fault::kCount) << i;
  s.read_errors = s.exo_read_errors = 1;
  EXPECT_EQ(checked(m, s, a, true), Fault::kCount);
  EXPECT_EQ(checked(m, s, a, true), Fault::kCount);
  EXPECT_EQ(checked(m, s, a, true), Fault::kDriverError);
  s.read_errors = s.exo_read_errors = 0;
  EXPECT_EQ(checked(m, s, a, true), Fault::kCount);
  s.psd_saturated[0] = true;
  for (int i = 0; i < 19; ++i) ASSERT_EQ(checked(m, s, a, true), Fault::kCount);
  EXPECT_EQ(checked(m, s, a, true), Fault::kPsdOutOfRange);
  s.psd_saturated[0] = false;
  // A PSD reading repeated bit for bit: the 100th repeat latches; one that changes never does.
  for (const double step_m : {0.0, 1e-6}) {
    SafetyMonitor p;
    p.configure(l);
    SensorFrame ps;
    Fault pf = Fault::kCount;
    int k = 0;
    while (pf == Fault::kCount && k < 1000) {
      ps.psd_err_m[0] = 0.002 + ((k & 1) ? 1e-6 : 0.0);  // the proximal PSD alive
      ps.psd_err_m[1] = 0.001 + ((k & 1) ? step_m : 0.0);
      pf = checked(p, ps, a, true);
      ++k;
    }
    if (step_m == 0.0) {
      EXPECT_EQ(pf, Fault::kPsdOutOfRange);
      EXPECT_EQ(k, 101);
    } else {
      EXPECT_EQ(pf, Fault::kCount);
    }
  }
  SafetyMonitor t;
  l.psd_stuck_streak = UINT32_MAX;  // the synthetic frame holds its PSD readings exactly
  t.configure(l);
  s.coil_current_a = 4.9;  // under the over-current limit, over the thermal rating
  Fault f = Fault::kCount;
  int n = 0;
  while (f == Fault::kCount && n < 100000) {
    f = checked(t, s, a, true);
    ++n;
  }
  EXPECT_EQ(f, Fault::kCoilI2t);
  EXPECT_NEAR(n, 42000.0 / (4.9 * 4.9 - 4.0), 2);
}

// Both current directions: the force pushes either way, a shorted amplifier can drive either.
TEST(Safety, OverCurrentEitherSignLatchesInThreeTicksAndNotAtTheLimit) {
  for (const double amps : {6.0, -6.0}) {
    SafetyMonitor m;
    m.configure(SafetyLimits{});
    SensorFrame s;
    ActuatorFrame a;
    s.coil_current_a = amps;
    EXPECT_EQ(checked(m, s, a, true), Fault::kCount) << amps;
    EXPECT_EQ(checked(m, s, a, true), Fault::kCount) << amps;
    EXPECT_EQ(checked(m, s, a, true), Fault::kCoilOverCurrent) << amps;
  }
  for (const double amps : {5.45, -5.45}) {  // 1 % under the 5.5 A limit: never
    SafetyMonitor m;
    m.configure(SafetyLimits{});
    SensorFrame s;
    ActuatorFrame a;
    s.coil_current_a = amps;
    for (int i = 0; i < 5; ++i) EXPECT_NE(checked(m, s, a, true), Fault::kCoilOverCurrent) << amps;
  }
}

// The exoskeleton response watch. One tick's step over 30 rad/s (the scenario's 400-count
// glitch, 63 mrad) latches at once in any state; 25 rad/s never does. A runaway (READY or ACTIVE)
// is a joint faster than 6 rad/s away from the finger: 10 ticks in a row latch it, the same speed
// toward the finger (tracking a fast finger) never does, nor the runaway with the motors not
// driven (SAFE_STOP). A motor command at its torque limit latches after 250 ticks. These frames
// are synthetic (a PSD reading held exactly, a joint that does not follow its command): the
// stuck-PSD watch and the drive's model residual would see them first, so they are off here
// (test_fault_matrix has them on the sim).
SafetyLimits jump_runaway_saturation_only() {
  SafetyLimits l;
  l.psd_stuck_streak = UINT32_MAX;
  l.exo_model_nm = 1e9;
  return l;
}
TEST(Safety, ExoskeletonJumpRunawayAndSaturation) {
  const double glitch_rad = 400 * rig::kExoRadPerCount[0];  // 62.8 mrad
  {
    SafetyMonitor m;
    m.configure(jump_runaway_saturation_only());
    SensorFrame s;
    ActuatorFrame a;
    EXPECT_EQ(checked(m, s, a, false), Fault::kCount);
    s.exo_theta_rad[1] += 0.025;  // 25 rad/s for one tick
    EXPECT_EQ(checked(m, s, a, false), Fault::kCount);
    s.exo_theta_rad[0] += glitch_rad;
    EXPECT_EQ(checked(m, s, a, false), Fault::kExoResponse) << "not tracking, and still";
  }
  for (const double e_m : {-0.002, 0.002}) {
    SafetyMonitor m;
    m.configure(jump_runaway_saturation_only());
    SensorFrame s;
    ActuatorFrame a;
    s.psd_err_m[0] = e_m;  // the finger ahead (+) or behind (-) the yoke
    (void)checked(m, s, a, true);
    // 8 rad/s away from the finger: the speed's sign opposite to the error's
    Fault f = Fault::kCount;
    int n = 0;
    while (f == Fault::kCount && n < 50) {
      s.exo_theta_rad[0] -= (e_m > 0 ? 1.0 : -1.0) * 0.008;
      f = checked(m, s, a, true);
      ++n;
    }
    EXPECT_EQ(f, Fault::kExoResponse) << e_m;
    EXPECT_EQ(n, 10) << e_m;
    // the same speed toward the finger, tracking: never; away but the motors off: never
    SafetyMonitor t;
    t.configure(jump_runaway_saturation_only());
    for (int k = 0; k < 100; ++k) {
      s.exo_theta_rad[0] += (e_m > 0 ? 1.0 : -1.0) * 0.008;
      ASSERT_EQ(checked(t, s, a, true), Fault::kCount) << k;
    }
    for (int k = 0; k < 100; ++k) {
      s.exo_theta_rad[0] -= (e_m > 0 ? 1.0 : -1.0) * 0.008;
      ASSERT_EQ(checked(t, s, a, false), Fault::kCount) << k;
    }
  }
  {
    SafetyMonitor m;
    m.configure(jump_runaway_saturation_only());
    SensorFrame s;
    ActuatorFrame a;
    a.exo_torque_nm[1] = -2.0;  // the distal motor at its limit
    for (int k = 1; k < 250; ++k) ASSERT_EQ(checked(m, s, a, true), Fault::kCount) << k;
    EXPECT_EQ(checked(m, s, a, true), Fault::kExoResponse);
  }
}

// The time between two readings is the measured one (SensorFrame::read_ns): a tick that woke
// 31 ms late saw the joint move 31 ticks' worth at a nominal speed, which is no jump.
TEST(Safety, ExoskeletonJumpUsesTheMeasuredTimeBetweenReads) {
  SafetyMonitor m;
  m.configure(SafetyLimits{});
  SensorFrame s;
  ActuatorFrame a;
  s.read_ns = 1'000'000;
  (void)checked(m, s, a, true);
  s.read_ns += 32'000'000;
  s.exo_theta_rad[0] += 0.032 * 5.0;  // 5 rad/s for 32 ms
  EXPECT_EQ(checked(m, s, a, true), Fault::kCount);
}

// The tick after an overrun runs at once: its reading comes microseconds after the one before.
// One encoder count (0.157 mrad) over 10 us is 15.7 rad/s, over 4 us 39 rad/s. The joint here is
// at rest, its motor holding its gravity (the drive's model residual exactly 0), and the count is
// its quantization (the joint a hair from a count's edge). Such a reading is no speed: no encoder
// jump, and the drive model's observer does not take its false momentum (J 15.7 rad/s =
// 0.014 N m s, a residual of 0.28 N m; restarted on it after the late tick before it, 3.6 ms, as
// the observer was, it stayed over 0.05 N m for 20 ticks and latched). A real jump at such a
// reading is seen one reading later, over both intervals.
TEST(Safety, AReadingMicrosecondsAfterTheLastIsNoSpeed) {
  struct Case {
    std::uint64_t short_ns;
    double step_counts;
    bool latches;
  };
  // (0 ns: the same sample time again, as the sim gives within one plant step.)
  for (const Case c : {Case{10'000, 1.0, false}, Case{4'000, 1.0, false}, Case{0, 1.0, false}, Case{10'000, 400.0, true}}) {
    SafetyLimits l;
    l.psd_stuck_streak = UINT32_MAX;  // the synthetic frame holds its PSD readings exactly
    SafetyMonitor m;
    m.configure(l);
    Supervisor sup;
    sup.init_done();
    SensorFrame s;
    s.exo_theta_rad = {0.5, -0.3};
    ActuatorFrame a;
    a.exo_torque_nm = gravity_of(s);  // holds the joints where they are
    std::uint64_t t = 1'000'000;
    auto read = [&](std::uint64_t dt_ns) {
      t += dt_ns;
      s.read_ns = t;
      m.check(s, a, true, sup, gravity_of(s));
      m.note_written(a);
    };
    read(0);
    for (int i = 0; i < 50; ++i) read(1'000'000);
    EXPECT_EQ(m.exo_margins().model, 0.0);
    read(3'600'000);  // a late tick: 3.6 ms since the last reading, the observer off
    s.exo_theta_rad[0] += c.step_counts * rig::kExoRadPerCount[0];
    read(c.short_ns);  // the tick that runs at once
    std::uint32_t n = 0;
    for (; n < 100 && !sup.safe_stop(); ++n) read(1'000'000 - c.short_ns);
    const auto what = std::to_string(c.step_counts) + " counts " + std::to_string(c.short_ns) + " ns after a late reading";
    if (c.latches) {
      EXPECT_EQ(sup.first_cause(), Fault::kExoResponse) << what;
      EXPECT_EQ(n, 1u) << what << ": one reading later";
    } else {
      EXPECT_FALSE(sup.safe_stop()) << what << ": " << to_string(sup.first_cause());
      // Restarted on the next reading, over both intervals: one count over 1 ms, 0.157 rad/s.
      EXPECT_LT(m.exo_margins().model, 0.1) << what;
      EXPECT_LT(m.exo_margins().step, 0.01) << what;
    }
  }
}

TEST(Safety, SupervisorLatchesAndNeedsAnExplicitClear) {
  Supervisor s;
  s.init_done();
  ASSERT_TRUE(s.activate());
  s.report(Fault::kPsdOutOfRange);
  s.report(Fault::kCoilI2t);
  EXPECT_TRUE(s.safe_stop());
  EXPECT_EQ(s.first_cause(), Fault::kPsdOutOfRange);
  EXPECT_TRUE(s.faults().has(Fault::kCoilI2t));
  EXPECT_FALSE(s.activate());  // no way back without the explicit command
  s.deactivate();
  EXPECT_TRUE(s.safe_stop());
  EXPECT_TRUE(s.clear_and_ready());
  EXPECT_EQ(s.state(), SupervisorState::kReady);
  EXPECT_EQ(ActuatorFrame::safe().coil_current_a, 0.0);
  EXPECT_FALSE(ActuatorFrame::safe().arm_power_enable);  // PUMA brakes hold the arm
}

// The stream moves a wall marked streamed (and no other): its surface follows each sample, a
// stream that stops holds it 0.05 s, then fades its force out over 0.2 s (the clay's defaults).
TEST(HapticsGlue, StreamedWallFollowsTheStreamAndFades) {
  Rig r;
  Scene s = wall_scene("moving", 1000.0, 0.0);
  s.count = 2;
  s.prims[0].wall.streamed = true;
  control::set_name(s.prims[1].name, "fixed");
  s.prims[1].kind = PrimitiveKind::kWall;
  s.prims[1].wall = control::WallParams{-0.05, control::Side::kBelow, 1000.0, 0.0, false};
  ASSERT_TRUE(r.h.offer(s).ok());
  r.tick(-0.012);
  r.tick(-0.012);
  EXPECT_NEAR(r.h.force_cmd_n(), 2.0, 1e-6);  // pos_m until the first sample: 2 mm deep
  r.h.set_surface(-0.011, 0.0, 1, 0);
  r.tick(-0.012);
  EXPECT_NEAR(r.h.force_cmd_n(), 1.0, 1e-6);  // the moving wall only: 1 mm deep
  TelemetrySample t;
  r.h.fill_telemetry(t);
  EXPECT_DOUBLE_EQ(t.surface_pos_m, -0.011);
  for (int i = 0; i < 149; ++i) r.tick(-0.012);  // 0.15 s since the sample: half-way down the fade
  EXPECT_NEAR(r.h.force_cmd_n(), 0.5, 0.01);
  for (int i = 0; i < 150; ++i) r.tick(-0.012);
  EXPECT_NEAR(r.h.force_cmd_n(), 0.0, 1e-9);
  r.h.set_surface(-0.010, 0.0, 2, 0);  // a new stream: full force again
  r.tick(-0.012);
  EXPECT_NEAR(r.h.force_cmd_n(), 2.0, 1e-6);
}

// The measured dt (Haptics::set_tick_dt): a finger moving at a constant 50 mm/s, and one skipped
// slot (2 ms between samples). The velocity estimate divides by the time that passed: it stays at
// 50 mm/s; divided by the nominal 1 ms it reads 2 v for one sample, a 1.6 % bump through the
// 5 Hz low-pass (b = 0.0155), which the second rig shows. The clamp: [0.25 ms, 10 ms].
TEST(HapticsGlue, ASkippedSlotUsesTheMeasuredInterval) {
  const double v = 0.05;
  Rig measured, nominal;
  double t = 0.0;
  for (int i = 0; i < 600; ++i, t += 1e-3) {
    measured.h.set_tick_dt(1e-3);
    measured.tick(v * t, false, false);
    nominal.tick(v * t, false, false);
  }
  EXPECT_NEAR(measured.h.finger_vel_mps(), v, 1e-6);
  t += 1e-3;  // the slot at t - 1 ms was skipped
  measured.h.set_tick_dt(2e-3);
  measured.tick(v * t, false, false);
  nominal.tick(v * t, false, false);
  std::printf("after a skipped slot: velocity %.6f m/s with the measured dt, %.6f m/s with 1 ms (true %.3f)\n",
              measured.h.finger_vel_mps(), nominal.h.finger_vel_mps(), v);
  EXPECT_NEAR(measured.h.finger_vel_mps(), v, 1e-6);
  EXPECT_GT(nominal.h.finger_vel_mps() - v, 0.01 * v);
  for (double dt : {1e-6, 0.25e-3, 2e-3, 10e-3, 2.0, 0.0, -1.0, std::nan("")}) {
    measured.h.set_tick_dt(dt);
    const double want = !(dt > 0.0) ? 1e-3 : std::min(std::max(dt, Haptics::kMinTickDtS), Haptics::kMaxTickDtS);
    EXPECT_EQ(measured.h.tick_dt_s(), want) << dt;
  }
  EXPECT_EQ(Haptics::kMinTickDtS, 0.25e-3);
  EXPECT_EQ(Haptics::kMaxTickDtS, 10e-3);
}
