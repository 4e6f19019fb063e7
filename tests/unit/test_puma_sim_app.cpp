// The dissertation's three PUMA figures through the image on the sim board: the App with its task
// table, RigIo and the real TRC004 and ADAC 5532 drivers over the emulated cards, the plant
// behind them, run tick by tick in lockstep as the executive does. The scene's mass primitive is
// the admittance (Fig. 3-12 and 3-13); the circle (Fig. 2-14) runs in PumaApp's circle mode.
// Figures are the plant's truth: the hand's force on the grip, the tool's position.
#include <gtest/gtest.h>

#if __has_include("emu/cards.hpp")
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "firmware/app/app.hpp"
#include "firmware/control/admission.hpp"
#include "firmware/rig/rig.hpp"
#include "tests/support/sim_app.hpp"

using namespace exo;
using namespace exo::app;
namespace cp = exo::control::puma;

namespace {

struct PumaSim {
  std::unique_ptr<App> a = std::make_unique<App>();
  std::uint64_t k = 0;

  bool open(const char* scenario) { return exo::test::open_on_sim(*a, scenario); }
  // One 1 ms tick of the task table; `each` runs after every control_puma tick.
  template <class F>
  void run(double seconds, F each) {
    const auto n = static_cast<std::uint64_t>(seconds * 1000.0 + 0.5);
    for (std::uint64_t end = k + n; k < end; ++k) {
      exo::test::run_tick(*a, k);
      if (k % 3 == 0) each(k * 1e-3);
    }
  }
  void run(double seconds) {
    run(seconds, [](double) {});
  }
  sim::Plant& plant() { return a->platform.plant(); }
  cp::Vec3 tool() const {
    const auto& q = a->platform.plant().puma.s.q_rad;
    return cp::forward(Eigen::Map<const cp::Vec6>(q.data())).p;
  }
  // READY for 0.1 s (the F/T and encoders have reported), then the scenario's scripted operator
  // (start_s = 0.1) starts the node, as `hapticctl nmt start` would.
  void activate() {
    run(0.1);
    ASSERT_NE(a->supervisor.state(), SupervisorState::kActive);
    run(0.001);
    ASSERT_EQ(a->supervisor.state(), SupervisorState::kActive);
  }
};

}  // namespace

TEST(PumaSimApp, SceneMassFiveKgLiftedAndHeldWeighs49N) {
  PumaSim r;
  ASSERT_TRUE(r.open("scenarios/puma_lift.toml"));
  r.activate();
  const cp::Vec3 x0 = r.tool();
  double fz = 0.0;
  int n = 0;
  r.run(6.9, [&](double t) {
    if (t >= 6.0) {
      fz += r.plant().grip_force_n().z;
      ++n;
    }
  });
  fz /= n;
  const cp::AdmittanceConfig& cfg = r.a->puma.loop.admittance().config();
  std::printf("image, scenes/mass.toml: steady hand force %.3f N (49.05 N), lift %.3f m, kin faults %u\n", fz,
              r.tool().z() - x0.z(), static_cast<unsigned>(r.a->puma.kin_faults));
  EXPECT_EQ(r.a->supervisor.state(), SupervisorState::kActive) << to_string(r.a->supervisor.first_cause());
  EXPECT_EQ(r.a->puma.scene_masses, 1u);
  EXPECT_EQ(cfg.mass_kg, cp::Vec3::Constant(5.0));
  EXPECT_EQ(cfg.gravity_z_mps2, -9.81);
  EXPECT_NEAR(fz, 49.05, 0.02 * 49.05);
  EXPECT_GT(r.tool().z() - x0.z(), 0.05);  // lifted, not just pulled on
  EXPECT_EQ(r.a->puma.kin_faults, 0u);
}

TEST(PumaSimApp, SceneMassTenKgPushedIntoTheWallStopsThere) {
  PumaSim r;
  ASSERT_TRUE(r.open("scenarios/puma_wall.toml"));
  r.activate();
  const cp::Vec3 x0 = r.tool();
  double y_max = -1.0;
  r.run(5.4, [&](double) { y_max = std::max(y_max, r.tool().y() - x0.y()); });
  const double y_end = r.tool().y() - x0.y();
  const double fy = r.plant().grip_force_n().y;
  std::printf("image, scenes/mass_wall.toml: wall at 0.1 m: max y %.4f m, final y %.4f m, hand force %.1f N\n", y_max,
              y_end, fy);
  EXPECT_EQ(r.a->supervisor.state(), SupervisorState::kActive) << to_string(r.a->supervisor.first_cause());
  ASSERT_EQ(r.a->puma.loop.admittance().config().wall_count, 1);
  EXPECT_NEAR(y_end, 0.1, 0.005);
  EXPECT_LT(y_max, 0.105);
  EXPECT_GT(fy, 40.0);  // still pushing: the wall holds
}

// The same push with the wall's spring reaction (wall_k_npm = 375 N/m, the dissertation's): the
// virtual mass sinks in until the spring carries the hand's push; the arm still stops at the wall.
TEST(PumaSimApp, SpringWallCarriesThePushAndTheArmStaysOnTheWall) {
  PumaSim r;
  ASSERT_TRUE(r.open("scenarios/puma_wall.toml"));
  control::Scene s = r.a->haptics.active_scene();
  s.prims[0].mass.wall_k_npm = 375.0;
  ASSERT_TRUE(r.a->haptics.offer(s).ok());
  r.activate();
  const cp::Vec3 x0 = r.tool();
  double y_max = -1.0;
  r.run(5.4, [&](double) { y_max = std::max(y_max, r.tool().y() - x0.y()); });
  const cp::CartesianTarget& tgt = r.a->puma.loop.admittance().target();
  const double fy = r.plant().grip_force_n().y;
  std::printf("image, spring wall 375 N/m: max y %.4f m, final y %.4f m, hand %.1f N, wall reaction %.1f N\n", y_max,
              r.tool().y() - x0.y(), fy, tgt.wall_force_n.y());
  EXPECT_TRUE(r.a->puma.loop.admittance().config().walls[0].reaction);
  EXPECT_LT(y_max, 0.105);
  EXPECT_NEAR(r.tool().y() - x0.y(), 0.1, 0.005);
  EXPECT_TRUE(tgt.in_contact);
  // The spring carries the push (at rest: reaction = -hand force, to the mass's damping).
  EXPECT_NEAR(-tgt.wall_force_n.y(), fy, 0.1 * fy);
}

namespace {

double circle_rms_m(cp::CtMode mode) {
  PumaSim r;
  EXPECT_TRUE(r.open("scenarios/puma_circle.toml"));
  r.a->puma.circle_mode = true;
  r.a->puma.loop.controller().set_mode(mode);
  r.activate();
  const double t_on = 0.1;
  double se = 0.0;
  int n = 0;
  // From 1.5 s on: the 0.5 s ramp and the start transient are over.
  r.run(3.899, [&](double t) {
    if (t - t_on >= 1.5) {
      se += r.a->puma.tracking_error_m * r.a->puma.tracking_error_m;
      ++n;
    }
  });
  EXPECT_EQ(r.a->supervisor.state(), SupervisorState::kActive) << to_string(r.a->supervisor.first_cause());
  EXPECT_EQ(r.a->puma.kin_faults, 0u);
  EXPECT_EQ(r.a->puma.saturations, 0u);  // within the rig's torque limits throughout
  return std::sqrt(se / std::max(n, 1));
}

}  // namespace

TEST(PumaSimApp, CircleComputedTorqueBeatsJointPdFiveTimes) {
  const double ct = circle_rms_m(cp::CtMode::kComputedTorqueAbbrev);
  const double pd = circle_rms_m(cp::CtMode::kJointPd);
  const double pdg = circle_rms_m(cp::CtMode::kJointPdGravity);
  std::printf("image circle RMS: CT abbrev %.5f m, joint PD %.5f m (%.1fx), PD + gravity %.5f m (%.1fx)\n", ct, pd,
              pd / ct, pdg, pdg / ct);
  EXPECT_GT(pd / ct, 5.0);
  EXPECT_LT(ct, 0.005);  // and the computed torque actually tracks the circle
}

// The rig's limits hold whatever the scene asks: a mass below the PUMA's minimum is refused by
// admission, and one that skipped admission (a test scene's override, honoured on the sim only)
// is raised to the minimum; the speed limit is capped by the rig's tool speed.
TEST(PumaSimApp, SceneMassIsBoundedByTheRig) {
  PumaSim r;
  ASSERT_TRUE(r.open("scenarios/puma_circle.toml"));  // scenes/mass.toml
  r.run(0.03);
  EXPECT_EQ(r.a->puma.scene_masses, 1u);
  control::Scene s{};
  control::set_name(s.name, "light");
  s.count = 1;
  s.prims[0].kind = control::PrimitiveKind::kMass;
  control::set_name(s.prims[0].name, "feather");
  s.prims[0].mass.mass_kg = 0.01;
  s.prims[0].mass.max_speed_mps = 1.0;
  const control::SceneError e = r.a->haptics.offer(s);
  EXPECT_FALSE(e.ok());
  EXPECT_STREQ(e.field.data(), "mass_kg");
  s.admission_override = true;
  EXPECT_EQ(r.a->haptics.offer(s).status, Status::kNoPermission);  // never from the host
  ASSERT_TRUE(r.a->haptics.offer(s, Haptics::SceneSource::kScenarioFile).ok());
  r.run(0.03);
  const cp::AdmittanceConfig& cfg = r.a->puma.loop.admittance().config();
  EXPECT_EQ(r.a->puma.scene_masses, 2u);
  EXPECT_EQ(r.a->puma.masses_raised, 1u);
  EXPECT_EQ(cfg.mass_kg, cp::Vec3::Constant(control::kMinAdmittanceMassKg));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(cfg.velocity_max_mps[i], std::min(1.0, rig::kPumaToolSpeedLimitMps[i]));
  EXPECT_EQ(cfg.wall_count, 0);
}

// An e-stop (scenarios/fault_arm_power_loss.toml: the arm's power off from 1.0 s to 1.5 s)
// through the emulated TRC004: the firmware latches "PUMA arm power lost" within a few periods,
// the brakes hold the arm, and SAFE_STOP stays when the e-stop is released: the arm is not
// powered again until the operator's reset.
TEST(PumaSimApp, EStopLatchesArmPowerLostAndStays) {
  PumaSim r;
  ASSERT_TRUE(r.open("scenarios/fault_arm_power_loss.toml"));
  double t_latch = -1.0;
  cp::Vec3 at_stop = cp::Vec3::Zero();
  r.run(2.5, [&](double t) {
    if (t_latch < 0 && r.a->supervisor.safe_stop()) {
      t_latch = t;
      at_stop = r.tool();
    }
  });
  std::printf("e-stop at 1.000 s: latched at %.3f s (%s), tool moved %.2f mm while stopped\n", t_latch,
              to_string(r.a->supervisor.first_cause()), 1e3 * (r.tool() - at_stop).norm());
  EXPECT_EQ(r.a->supervisor.first_cause(), Fault::kPumaPowerLost);
  EXPECT_GT(t_latch, 1.0);
  EXPECT_LT(t_latch, 1.0 + 0.003 * (rig::kPumaPowerOffReads + 2));
  EXPECT_EQ(r.a->supervisor.state(), SupervisorState::kSafeStop);
  // The e-stop was released at 1.5 s: the firmware keeps the arm unpowered on its brakes.
  EXPECT_FALSE(r.plant().arm_power());
  EXPECT_LT((r.tool() - at_stop).norm(), 1e-3);
}

#else
TEST(PumaSimApp, NeedsTheSimBoard) { GTEST_SKIP() << "sim board only"; }
#endif
