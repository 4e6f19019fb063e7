// The rig as one machine through the image on the sim board (issue 12): the App with its task
// table, RigIo and the drivers over the emulated cards, the plant's one kinematic chain behind
// them (the exoskeleton on the PUMA's flange, the hand one body with the grip, the coil's
// reaction into the arm, the 1.3 kg payload). Figures are the plant's truth.
#include <gtest/gtest.h>

#if __has_include("emu/cards.hpp")
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "firmware/app/app.hpp"
#include "firmware/control/puma_kinematics.hpp"
#include "tests/support/sim_app.hpp"

using namespace exo;
using namespace exo::app;
namespace cp = exo::control::puma;

namespace {

struct RigSim {
  std::unique_ptr<App> a = std::make_unique<App>();
  std::uint64_t k = 0;
  bool open(const char* scenario) { return exo::test::open_on_sim(*a, scenario); }
  sim::Plant& plant() { return a->platform.plant(); }
  // One tick; each(t, truth_at_tick_start) after it, with the plant's finger along the rendered
  // axis at the instant the tick's sensors were read.
  template <class F>
  void run(double seconds, F each) {
    const auto n = static_cast<std::uint64_t>(seconds * 1000.0 + 0.5);
    for (std::uint64_t end = k + n; k < end; ++k) {
      const double truth = plant().finger_axis_m();
      exo::test::run_tick(*a, k);
      each(static_cast<double>(k) * 1e-3, truth);
    }
  }
  // The flange's speed [m/s] (frame 6 origin) from the plant's joint state.
  double flange_speed_mps() {
    const auto& q = plant().puma.s.q_rad;
    const auto& qd = plant().puma.s.qd_radps;
    const cp::Vec6 v = cp::jacobian(Eigen::Map<const cp::Vec6>(q.data())) * Eigen::Map<const cp::Vec6>(qd.data());
    return v.head<3>().norm();
  }
};

}  // namespace

// Eq. 5.1 in the world frame against the chain's truth while the hand sweeps the arm 0.3 m at up
// to 0.2 m/s and back (scenarios/long_reach.toml): 0.3 mm RMS and 1 mm max (issue 12). The wall
// stops the true finger at 10 mm + 3 N / 2333 N/m = 11.286 mm within 0.5 mm during the sweep.
TEST(RigChain, LongReachFingerEstimateAndWorldFixedWall) {
  RigSim r;
  ASSERT_TRUE(r.open("scenarios/long_reach.toml"));
  double sq = 0.0, worst = 0.0, v_max = 0.0, wall_worst = 0.0, y_puma_min = 0.0, y_puma_max = 0.0;
  double y_max = -1.0;
  int n = 0, n_wall = 0;
  double sweep_m = 0.0;
  const double y0 = r.plant().finger_world_m().y;
  r.run(8.0, [&](double t, double truth) {
    const double e = r.a->haptics.finger_pos_m() - truth;
    sq += e * e;
    ++n;
    worst = std::max(worst, std::fabs(e));
    v_max = std::max(v_max, r.flange_speed_mps());
    sweep_m = std::max(sweep_m, r.plant().finger_world_m().y - y0);
    y_puma_min = std::min(y_puma_min, r.a->haptics.y_puma_m());
    y_puma_max = std::max(y_puma_max, r.a->haptics.y_puma_m());
    y_max = std::max(y_max, truth);
    if (t >= 2.0 && t <= 3.7) {  // pressing 3 N while the arm moves out
      wall_worst = std::max(wall_worst, std::fabs(r.plant().finger_axis_m() - (0.010 + 3.0 / 2333.0)));
      ++n_wall;
    }
  });
  const double rms = std::sqrt(sq / n);
  std::printf("long reach: estimate - truth %.4f mm RMS, %.4f mm max; flange up to %.3f m/s over %.3f m; "
              "wall: true finger within %.4f mm of 11.286 mm; y_puma %.2f..%.2f mm; clicks %u\n",
              rms * 1e3, worst * 1e3, v_max, sweep_m, wall_worst * 1e3, y_puma_min * 1e3, y_puma_max * 1e3,
              r.a->haptics.button_clicks());
  EXPECT_EQ(r.a->supervisor.state(), SupervisorState::kActive) << to_string(r.a->supervisor.first_cause());
  EXPECT_EQ(r.a->supervisor.faults().bits, 0u);
  EXPECT_GT(sweep_m, 0.29);                      // the hand carried the arm 0.3 m
  EXPECT_GT(v_max, 0.15);                        // ... at up to 0.2 m/s
  EXPECT_LT(v_max, 0.23);
  EXPECT_LT(rms, 0.3e-3);
  EXPECT_LT(worst, 1.0e-3);
  EXPECT_GT(n_wall, 1000);
  EXPECT_LT(wall_worst, 0.5e-3);
  EXPECT_EQ(r.a->haptics.button_clicks(), 1u);   // and the button on the way back
  EXPECT_EQ(r.a->puma.kin_faults, 0u);
}

// Fig. 5-5/5-6 as the dissertation ran it (scenarios/haptics_fig55.toml): the hand carries the
// PUMA down 9.5 cm by admittance and the finger meets the world-fixed wall at -10 cm three times.
// Eq. 5.1's three terms sum to the estimate, and the estimate is the plant's truth.
TEST(RigChain, FigFiveFiveHandCarriesTheArmDownOntoTheWorldFixedWall) {
  RigSim r;
  ASSERT_TRUE(r.open("scenarios/haptics_fig55.toml"));
  double sq = 0.0, worst = 0.0, sum_worst = 0.0, y_puma_min = 0.0, f_max = 0.0, y_min = 0.0;
  int n = 0, contacts = 0;
  bool in = false;
  double in_s = 0.0, last_s = 0.0;
  r.run(7.5, [&](double t, double truth) {
    last_s = t;
    const Haptics& h = r.a->haptics;
    const double e = h.finger_pos_m() - truth;
    sq += e * e;
    ++n;
    worst = std::max(worst, std::fabs(e));
    sum_worst = std::max(sum_worst, std::fabs(h.y_puma_m() + h.y_exo_m() + h.e_psd_m() - h.finger_pos_m()));
    y_puma_min = std::min(y_puma_min, h.y_puma_m());
    y_min = std::min(y_min, r.plant().finger_axis_m());
    const double f = std::fabs(r.plant().coil_force_n());
    f_max = std::max(f_max, f);
    // A contact ends below half the threshold (the release's noise at 2 N is one contact) and
    // counts when it lasted 50 ms (a press; not the first touch's one-sample impact spike), as
    // the scenario's [expect] counts them (min_s).
    if (f > 2.0 && !in) {
      in = true;
      in_s = t;
    } else if (in && f < 1.0) {
      in = false;
      if (t - in_s >= 0.05) ++contacts;
    }
  });
  if (in && last_s - in_s >= 0.05) ++contacts;  // still pressing at the end
  const double rms = std::sqrt(sq / n);
  std::printf("Fig. 5-5/5-6: y_puma down to %.1f mm (dissertation -100 mm); %d contacts (3); deepest %.2f mm "
              "(wall -100 mm, 7 N / 2333 N/m: -103.0); max force %.2f N (over 6, 7 N); y_puma + y_exo + e_PSD "
              "vs the plant's truth: %.4f mm RMS, %.4f mm max\n",
              y_puma_min * 1e3, contacts, y_min * 1e3, f_max, rms * 1e3, worst * 1e3);
  EXPECT_EQ(r.a->supervisor.state(), SupervisorState::kActive) << to_string(r.a->supervisor.first_cause());
  EXPECT_LT(sum_worst, 1e-12);
  EXPECT_LT(y_puma_min, -0.09);
  EXPECT_GT(y_puma_min, -0.105);
  EXPECT_EQ(contacts, 3);
  EXPECT_GT(f_max, 6.0);
  EXPECT_NEAR(y_min, -0.100 - 7.0 / 2333.0, 0.4e-3);
  EXPECT_LT(rms, 0.3e-3);
  EXPECT_LT(worst, 1.0e-3);
}

// The payload: the plant's arm carries the 1.3 kg exoskeleton, and so does the firmware's model.
// With no hand on the grip the admittance holds the arm: under 1 mm of drift in 10 s.
TEST(RigChain, ArmHoldsStillWithThePayload) {
  RigSim r;
  ASSERT_TRUE(r.open("scenarios/long_reach.toml"));
  r.plant().hand.stiffness_npm = {0.0, 0.0, 0.0};  // nobody at the grip
  r.plant().hand.damping_nspm = {0.0, 0.0, 0.0};
  r.plant().finger_intent.clear();     // the finger rests at home
  r.plant().hand_intent.clear();
  r.run(0.5, [](double, double) {});
  ASSERT_EQ(r.a->supervisor.state(), SupervisorState::kActive);
  const cp::Vec3 x0 = r.a->puma.tool_pos_m;
  double drift = 0.0;
  r.run(10.0, [&](double, double) { drift = std::max(drift, (r.a->puma.tool_pos_m - x0).norm()); });
  std::printf("payload hold: drift %.4f mm in 10 s\n", drift * 1e3);
  EXPECT_EQ(r.a->supervisor.state(), SupervisorState::kActive);
  EXPECT_LT(drift, 1e-3);
}

// The payload changes the joint-2 torque that holds the arm by m g x: 1.3 kg at the horizontal
// distance x of its centre of mass from joint 2's axis. Measured: the torque the firmware commands
// (through the TRC004's DAC) once the arm rests, with and without the payload on the plant's arm
// (friction off, so that the rest torque is the gravity torque alone).
TEST(RigChain, PayloadChangesTheJointTwoGravityTorqueByItsWeight) {
  auto rest_torque = [](bool payload) {
    RigSim r;
    EXPECT_TRUE(r.open("scenarios/long_reach.toml"));
    sim::PumaParams& p = r.plant().puma.p;
    p.friction = false;
    if (!payload) {
      p.mass_kg = cp::kBareArm.mass_kg;
      p.com_m = cp::kBareArm.com_m;
      p.inertia_kgm2 = cp::kBareArm.inertia_kgm2;
    }
    r.plant().hand.stiffness_npm = {0.0, 0.0, 0.0};
    r.plant().hand.damping_nspm = {0.0, 0.0, 0.0};
    r.plant().finger_intent.clear();
    r.plant().hand_intent.clear();
    double tau2 = 0.0;
    int n = 0;
    r.run(3.0, [&](double t, double) {
      if (t >= 2.0) {
        tau2 += r.plant().puma_torque_applied_nm()[1];
        ++n;
      }
    });
    return tau2 / n;
  };
  const double with = rest_torque(true), without = rest_torque(false);
  // The payload's centre of mass at the start pose: on z6, 0.08 m beyond the wrist centre.
  const cp::Vec6 q0 = (cp::Vec6() << 0.0, 0.3, -0.3, 0.0, 0.6, 0.0).finished();
  const cp::Pose f = cp::forward(q0);
  const cp::Vec3 com = f.p + f.R * cp::Vec3(0.0, 0.0, cp::kExoPayload.com_m[2]);
  // Joint 2's axis at q1 = 0 is horizontal through the base z axis (along base y): the weight's
  // moment arm is the centre of mass's base x.
  const double want = cp::kExoPayload.mass_kg * cp::kGravity_mps2 * com.x();
  std::printf("joint-2 rest torque: %.3f N m with the payload, %.3f N m without: %.3f N m (m g x = %.3f N m)\n",
              with, without, with - without, want);
  EXPECT_NEAR(std::fabs(with - without), want, 0.02 * want);
}
#endif
