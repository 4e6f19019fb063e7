// Closed loop on the sim board: the real image composition (App, its task table, RigIo and the
// drivers over the emulated cards, the plant) runs the haptics scenarios in lockstep, and the
// plant's truth is checked against what the laws promise.
#include <gtest/gtest.h>

#if __has_include("emu/cards.hpp")
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "firmware/app/app.hpp"
#include "firmware/app/app_counters.hpp"
#include "tests/support/sim_app.hpp"

using namespace exo;
using namespace exo::app;

namespace {

struct Sample {
  double t_s, finger_m, coil_force_n, force_cmd_n, damping;
  SupervisorState state;
};

struct SimApp {
  std::unique_ptr<App> a = std::make_unique<App>();
  std::vector<Sample> log;

  bool open(const char* scenario) { return exo::test::open_on_sim(*a, scenario); }
  // Runs the task table tick by tick as the executive does; activates at t = 0.
  void run(double seconds) {
    const auto n = static_cast<std::uint64_t>(seconds * 1000.0 + 0.5);
    for (std::uint64_t k = 0; k < n; ++k) {
      exo::test::run_tick(*a, k, k == 0);
      auto& pl = a->platform.plant();
      if (std::getenv("EXO_HAPTICS_TRACE") && k % 50 == 0)
        std::printf("t %.3f puma %.7f finger %.5f psd %.5f %.5f coil %.3f cmd %.3f state %s cause %s theta %.4f\n", k * 1e-3,
                    a->haptics.y_puma_m(), a->platform.plant().finger.s.pos_m, a->sensors.psd_err_m[0], a->sensors.psd_err_m[1],
                    a->platform.plant().coil_force_n(), a->haptics.force_cmd_n(), to_string(a->supervisor.state()),
                    to_string(a->supervisor.first_cause()), a->sensors.exo_theta_rad[0]);
      // The finger in the world along the rendered axis: the plant's finger (exoskeleton frame)
      // plus the PUMA's motion, which is what eq. 5.1 estimates (exactly, on the sim).
      log.push_back({k * 1e-3, a->haptics.finger_pos_m(), pl.coil_force_n(), a->haptics.force_cmd_n(),
                     a->telemetry.passivity_damping_nspm, a->supervisor.state()});
    }
  }
  // Peak-to-peak of a logged quantity (default: the finger position) over [t0, t1).
  double p2p(double t0, double t1, double Sample::*field = &Sample::finger_m) const {
    double lo = 1e9, hi = -1e9;
    for (const Sample& s : log)
      if (s.t_s >= t0 && s.t_s < t1) {
        lo = std::min(lo, s.*field);
        hi = std::max(hi, s.*field);
      }
    return hi - lo;
  }
  // Peak-to-peak of the finger's oscillation over [t0, t1): the position minus its 50 ms centred
  // mean, so that the slow drift of the PUMA (admittance mode, following the hand) is left out
  // and a contact oscillation (tens of Hz) is not.
  double osc_p2p(double t0, double t1) const {
    double lo = 1e9, hi = -1e9;
    const std::size_t w = 25;  // ticks each side
    for (std::size_t i = w; i + w < log.size(); ++i) {
      if (log[i].t_s < t0 || log[i].t_s >= t1) continue;
      double m = 0;
      for (std::size_t j = i - w; j <= i + w; ++j) m += log[j].finger_m;
      const double r = log[i].finger_m - m / static_cast<double>(2 * w + 1);
      lo = std::min(lo, r);
      hi = std::max(hi, r);
    }
    return hi - lo;
  }
  double max_abs_coil(double t0 = 0, double t1 = 1e9) const {
    double m = 0;
    for (const Sample& s : log)
      if (s.t_s >= t0 && s.t_s < t1) m = std::max(m, std::fabs(s.coil_force_n));
    return m;
  }
};

}  // namespace

// Contact lost while pressing: the finger bounces off the wall (the grown oscillation's limit
// cycle on a unilateral wall).
int contact_losses(const SimApp& r, double t0, double t1) {
  int n = 0;
  bool in = false;
  for (const Sample& s : r.log) {
    if (s.t_s < t0 || s.t_s >= t1) continue;
    const bool now = std::fabs(s.force_cmd_n) > 1e-6;
    if (in && !now) ++n;
    in = now;
  }
  return n;
}

// One admission: the image's table (built from its HapticsConfig at init) is the one hapticctl
// check, push and stability use (control::image_admission_table()), point for point.
TEST(HapticsSim, TheImageAdmitsOnTheHostToolsTable) {
  SimApp r;
  ASSERT_TRUE(r.open("scenarios/haptics_wall_stable.toml"));
  const control::AdmissionTable& img = r.a->haptics.admission();
  const control::AdmissionTable& host = control::image_admission_table();
  EXPECT_EQ(img.config(), host.config());
  for (std::size_t i = 0; i < control::AdmissionTable::kPoints; ++i) {
    EXPECT_EQ(img.grid_b(i), host.grid_b(i)) << i;
    EXPECT_EQ(img.grid_k(i), host.grid_k(i)) << i;
  }
}

// The image hands the haptics laws the executive's measured interval, wake to wake: 1 ms per
// slot, 3 ms after two skipped slots, the period on the first tick.
TEST(HapticsSim, TheLawsGetTheMeasuredInterval) {
  SimApp r;
  ASSERT_TRUE(r.open("scenarios/haptics_wall_stable.toml"));
  exo::test::run_tick(*r.a, 0, true);
  EXPECT_EQ(r.a->haptics.tick_dt_s(), 1e-3);
  exo::test::run_tick(*r.a, 1);
  EXPECT_DOUBLE_EQ(r.a->haptics.tick_dt_s(), 1e-3);
  exo::test::run_tick(*r.a, 4);  // slots 2 and 3 skipped
  EXPECT_DOUBLE_EQ(r.a->haptics.tick_dt_s(), 3e-3);
  exo::test::run_tick(*r.a, 5);
  EXPECT_DOUBLE_EQ(r.a->haptics.tick_dt_s(), 1e-3);
}

TEST(HapticsSim, WallAtPointEightKmaxSettles) {
  SimApp r;
  ASSERT_TRUE(r.open("scenarios/haptics_wall_stable.toml"));
  r.run(3.0);
  EXPECT_EQ(r.a->supervisor.state(), SupervisorState::kActive) << to_string(r.a->supervisor.first_cause());
  const double late = r.osc_p2p(2.0, 3.0);
  std::printf("0.8 K_max: finger oscillation p2p %.3g mm (2-3 s), %d contact losses, coil force %.3g N at the end\n", late * 1e3,
              contact_losses(r, 1.5, 3.0), r.log.back().coil_force_n);
  // Resting on the wall: what ripple remains is forced (the hand's tremor, the PUMA term's
  // encoder steps), well under the unstable wall's (0.5 mm, haptics_wall_unstable).
  EXPECT_LT(late, 0.2e-3);
  EXPECT_EQ(contact_losses(r, 1.5, 3.0), 0);
  EXPECT_LT(r.log.back().coil_force_n, -0.2);  // pressing: the wall pushes back down
}

TEST(HapticsSim, WallAtOnePointTwoKmaxGrowsAndIsCaught) {
  // Without the guard: the oscillation grows until the finger bounces off the wall.
  SimApp bare;
  ASSERT_TRUE(bare.open("scenarios/haptics_wall_unstable.toml"));
  EXPECT_EQ(bare.a->haptics.counters().overrides_used, 1u);  // the scenario said so explicitly
  bare.a->haptics.set_passivity_enabled(false);
  bare.run(3.0);
  // With it (the image's configuration).
  SimApp r;
  ASSERT_TRUE(r.open("scenarios/haptics_wall_unstable.toml"));
  r.run(3.0);
  double t_guard = -1;
  for (const Sample& s : r.log)
    if (t_guard < 0 && s.damping > 0) t_guard = s.t_s;
  std::printf("1.2 K_max: unguarded oscillation p2p %.3g mm with %d contact losses; guarded %.3g mm, %d losses, "
              "guard from %.3f s, state %s\n",
              bare.osc_p2p(2.0, 3.0) * 1e3, contact_losses(bare, 1.5, 3.0), r.osc_p2p(2.0, 3.0) * 1e3,
              contact_losses(r, 1.5, 3.0), t_guard, to_string(r.a->supervisor.state()));
  EXPECT_GT(contact_losses(bare, 1.5, 3.0), 10);
  EXPECT_GT(bare.osc_p2p(2.0, 3.0), 0.2e-3);
  EXPECT_GT(t_guard, 0.0);
  const bool stopped = r.a->supervisor.state() == SupervisorState::kSafeStop;
  EXPECT_TRUE(stopped || (r.osc_p2p(2.0, 3.0) < 0.5 * bare.osc_p2p(2.0, 3.0) && contact_losses(r, 1.5, 3.0) == 0))
      << "the guard neither calmed it nor stopped it";
}

// The guard's trip (a deficit its capped damping cannot remove) reaches SAFE_STOP through the
// composed image: supervise reports it, the supervisor latches it as the cause, the coil lets go.
// No scene the sim admits comes near the configured 0.05 J (a 20000 N/m wall at 0 N s/m, overridden,
// stays within 2 mJ: the guard's damping keeps up), so the threshold is lowered to 50 uJ, under
// the deficit the 1.2 K_max wall reaches before the guard calms it (0.13 mJ in its telemetry).
TEST(HapticsSim, ATrippedPassivityGuardLatchesSafeStop) {
  SimApp r;
  ASSERT_TRUE(r.open("scenarios/haptics_wall_unstable.toml"));
  r.a->haptics.set_passivity_fault_energy_j(50e-6);
  r.run(3.0);
  EXPECT_EQ(r.a->supervisor.state(), SupervisorState::kSafeStop);
  EXPECT_EQ(r.a->supervisor.first_cause(), Fault::kPassivityGuard) << to_string(r.a->supervisor.first_cause());
  double t_stop = -1;
  for (const Sample& s : r.log)
    if (t_stop < 0 && s.state == SupervisorState::kSafeStop) t_stop = s.t_s;
  ASSERT_GT(t_stop, 0.5);  // in contact (the press starts at 0.5 s), not at the start
  // The coil's current decays with its L/R lag (0.14 ms) once the DAC is at 0: gone in 10 ms.
  EXPECT_LT(r.max_abs_coil(t_stop + 0.01, 3.0), 0.05);
}

TEST(HapticsSim, StiffWallPushedOverSixNewtonsAsFigFiveSix) {
  SimApp r;
  ASSERT_TRUE(r.open("scenarios/haptics_wall_fig56.toml"));
  r.run(4.0);
  EXPECT_EQ(r.a->supervisor.state(), SupervisorState::kActive) << to_string(r.a->supervisor.first_cause());
  const double fmax = r.max_abs_coil(1.5, 2.5);
  // Force-penetration slope over the pressing phase.
  double pen = 0, f = 0;
  for (const Sample& s : r.log)
    if (s.t_s > 2.0 && s.t_s < 2.5) {
      pen += s.finger_m - 0.010;
      f += -s.coil_force_n;
    }
  std::printf("Fig. 5-6: max coil force %.3g N, slope %.0f N/m\n", fmax, f / pen);
  EXPECT_GT(fmax, 6.0);
  EXPECT_NEAR(f / pen, 2333.0, 0.1 * 2333.0);
}

// The telemetry sample carries the measured side too (the clay on the graphics host is driven by
// the actual contact force): at a telemetry tick (phase 5 of 10) it equals the tick's sensors,
// and the actual force is the plant's, within the current monitor's resolution.
TEST(HapticsSim, TelemetryCarriesTheMeasuredForceAndSensors) {
  SimApp r;
  ASSERT_TRUE(r.open("scenarios/haptics_wall_fig56.toml"));
  r.run(2.006);  // the last tick, 2005, is a telemetry tick; the finger presses the wall
  const TelemetrySample& t = r.a->telemetry;
  const SensorFrame& s = r.a->sensors;
  ASSERT_EQ(t.tick, 2005u);
  const double truth = r.a->platform.plant().coil_force_n();
  std::printf("telemetry: actual force %.4f N, plant %.4f N, commanded %.4f N\n", t.force_act_n, truth, t.force_cmd_n);
  EXPECT_GT(std::fabs(truth), 1.0);
  EXPECT_NEAR(t.force_act_n, truth, 0.02 * std::fabs(truth));
  EXPECT_EQ(t.coil_current_act_a, s.coil_current_a);
  for (unsigned i = 0; i < 2; ++i) {
    EXPECT_EQ(t.psd_err_m[i], s.psd_err_m[i]);
    EXPECT_EQ(t.exo_theta_rad[i], s.exo_theta_rad[i]);
  }
  for (unsigned i = 0; i < 6; ++i) {
    EXPECT_EQ(t.puma_q_rad[i], s.puma_q_rad[i]);
    EXPECT_EQ(t.ft[i], s.ft[i]);
    EXPECT_EQ(t.puma_torque_nm[i], r.a->actuators.puma_torque_nm[i]);
  }
  EXPECT_NE(t.exo_theta_rad[0], 0.0);
}

// Free-space tracking: in a ramp the exoskeleton lags the finger by e = b v / (kp r), b the
// joint's damping (the motor's back-EMF through the voltage amplifier, Kt Ke G^2 / R, plus the
// viscous friction and the loop's motor damping kv), v the finger's speed along its arc, r the
// coil radius, kp the loop's PSD gain. The lag must stay well inside the coil's uniform field.
TEST(HapticsSim, ExoskeletonTracksAFingerRampWithTheAnalyticLag) {
  SimApp r;
  ASSERT_TRUE(r.open("scenarios/exo_tracking_ramp.toml"));
  const sim::ExoParams& ep = r.a->platform.plant().exo.p;
  const control::ExoTrackingParams tp{};
  const double g = ep.gear_ratio[0];
  const double b = ep.torque_const_nm_per_a[0] * ep.torque_const_nm_per_a[0] * g * g / ep.winding_ohm[0] +
                   ep.viscous_nms[0] + tp.kv_nms_per_rad[0];
  const double radius = HapticsConfig{}.coil_radius_m;
  std::vector<double> err;
  for (std::uint64_t k = 0; k < 2000; ++k) {
    exo::test::run_tick(*r.a, k);
    err.push_back(r.a->sensors.psd_err_m[0]);
  }
  const auto mean = [&](double t0, double t1) {
    double s = 0;
    int n = 0;
    for (std::size_t k = static_cast<std::size_t>(t0 * 1000); k < static_cast<std::size_t>(t1 * 1000); ++k) s += err[k], ++n;
    return s / n;
  };
  double worst = 0;
  for (double e : err) worst = std::max(worst, std::fabs(e));
  const double slow = std::fabs(mean(0.35, 0.48)), fast = std::fabs(mean(1.07, 1.13));
  const double slow_expected = b * 0.1 / (tp.kp_nm_per_m[0] * radius), fast_expected = b * 0.2 / (tp.kp_nm_per_m[0] * radius);
  std::printf("tracking lag: %.3f mm at 0.1 m/s (analytic %.3f), %.3f mm at 0.2 m/s (analytic %.3f), worst %.3f mm\n",
              1e3 * slow, 1e3 * slow_expected, 1e3 * fast, 1e3 * fast_expected, 1e3 * worst);
  EXPECT_NEAR(slow, slow_expected, 0.1 * slow_expected);
  EXPECT_NEAR(fast, fast_expected, 0.15 * fast_expected);
  EXPECT_LT(worst, 0.5 * r.a->platform.plant().coil.p.field_halfwidth_m);
  EXPECT_EQ(r.a->supervisor.state(), SupervisorState::kReady);  // tracking runs in READY; nothing latched
  EXPECT_EQ(r.a->supervisor.faults().bits, 0u);
}

// The application's counters (object 0x2003, the exit line) gather what the parts counted: an
// AT-MIO-16 that never converts shows as driver timeouts, a push beyond the coil's limit as
// clamped force commands.
TEST(HapticsSim, AppCountersGatherTheDriversAndTheLaws) {
  SimApp adc;
  ASSERT_TRUE(adc.open("scenarios/fault_adc_no_convert.toml"));
  adc.run(1.5);
  AppCounterValues v{};
  collect_app_counters(*adc.a, v);
  const std::uint32_t mio_timeouts = adc.a->rig.mio.counters().timeouts;
  EXPECT_GT(mio_timeouts, 100u);  // every PSD read from 1 s on
  EXPECT_EQ(v[static_cast<unsigned>(link::AppCounter::kDriverTimeouts)], mio_timeouts + adc.a->rig.enc.counters().timeouts +
                                                                            adc.a->rig.ao.counters().timeouts +
                                                                            adc.a->rig.trc.counters().timeouts +
                                                                            adc.a->rig.ft.counters().timeouts);
  EXPECT_EQ(v[static_cast<unsigned>(link::AppCounter::kReadErrors)], adc.a->rig.counters().read_errors);
  SimApp coil;
  ASSERT_TRUE(coil.open("scenarios/haptics_coil_limit.toml"));
  coil.run(3.0);
  collect_app_counters(*coil.a, v);
  EXPECT_GT(v[static_cast<unsigned>(link::AppCounter::kCoilForceClamped)], 0u);
  EXPECT_EQ(v[static_cast<unsigned>(link::AppCounter::kCoilForceClamped)], coil.a->haptics.counters().force_clamped);
  EXPECT_EQ(v[static_cast<unsigned>(link::AppCounter::kScenesInstalled)], 1u);
}

TEST(HapticsSim, CoilForceNeverAboveItsLimit) {
  SimApp r;
  ASSERT_TRUE(r.open("scenarios/haptics_coil_limit.toml"));
  r.run(4.0);
  const double fmax = r.max_abs_coil();
  std::printf("coil limit: max coil force %.4f N, commanded %.4f A\n", fmax, r.a->haptics.coil_current_cmd_a());
  EXPECT_LE(fmax, 9.41);
  EXPECT_GT(fmax, 9.0);  // the push really was beyond the limit
  EXPECT_GT(r.a->haptics.counters().force_clamped, 0u);
}

TEST(HapticsSim, ButtonClicks) {
  SimApp r;
  ASSERT_TRUE(r.open("scenarios/haptics_button.toml"));
  r.run(4.0);
  EXPECT_EQ(r.a->supervisor.state(), SupervisorState::kActive) << to_string(r.a->supervisor.first_cause());
  // The force rises to the detent (2 N), drops to 1.2 N at the click, then stiffens.
  double peak_before = 0, min_after = 1e9;
  bool dropped = false;
  for (const Sample& s : r.log) {
    const double f = -s.force_cmd_n;
    if (!dropped) {
      peak_before = std::max(peak_before, f);
      if (peak_before > 1.8 && f < 1.4) dropped = true;
    }
  }
  for (const Sample& s : r.log)
    if (s.t_s > 0.0 && dropped) min_after = std::min(min_after, -s.force_cmd_n);
  std::printf("button: detent peak %.3g N, click %s\n", peak_before, dropped ? "yes" : "no");
  EXPECT_NEAR(peak_before, 2.0, 0.3);
  EXPECT_TRUE(dropped);
  EXPECT_EQ(r.a->haptics.button_clicks(), 1u);
}

TEST(HapticsSim, YoyoOscillatesAndDiesOut) {
  SimApp r;
  ASSERT_TRUE(r.open("scenarios/haptics_yoyo.toml"));
  r.run(8.0);
  EXPECT_EQ(r.a->supervisor.state(), SupervisorState::kActive) << to_string(r.a->supervisor.first_cause());
  const double early = r.p2p(1.0, 2.0, &Sample::force_cmd_n), late = r.p2p(7.0, 8.0, &Sample::force_cmd_n);
  std::printf("yo-yo: force p2p %.3g N (1-2 s) -> %.3g N (7-8 s)\n", early, late);
  EXPECT_GT(early, 0.02);
  EXPECT_LT(late, 0.05 * early);  // envelope exp(-t / 1 s): 6 s later below 1 %
}
#endif
