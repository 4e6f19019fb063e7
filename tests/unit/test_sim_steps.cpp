// The error each of the plant's steps adds, measured against a 10x finer run (issue 15): the
// plant alone (the full chain, the PUMA powered) under a simple 1 kHz loop written here (joint PD
// with gravity feed-forward, a coil current sine, the exoskeleton tracking the finger on the PSD
// error, a finger and a hand intent that move), run at the default steps, with only the fast step
// (finger, coil, exoskeleton) 10x finer, with only the arm's step 10x finer, and with both 10x
// finer (the reference). Each observable is compared with the reference at every 1 ms tick.
// The tremor is off: it is a random process drawn per step, so two step sizes draw two
// realisations. The arm's own step must add less than the fast step on what the haptics see and
// put the arm off by less than it moves in one tick; docs/sim.md's table is this test's output
// (EXO_REGEN_DOCS=1, `make sim-steps-doc`; stale fails).
#include <gtest/gtest.h>

// The sim board only.
#if __has_include("plant/plant.hpp")
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "boards/sim/plant/plant.hpp"
#include "firmware/control/exo.hpp"
#include "firmware/rig/rig.hpp"
#include "tests/support/generated_doc.hpp"

namespace {

using exo::sim::Plant;
using exo::sim::V3;
using exo::sim::Vec6;
namespace rig = exo::rig;

constexpr double kRunS = 2.0;
constexpr double kPi = 3.141592653589793;

struct Sample {
  double finger_m, distal_m, coil_n, exo_rad, tool_m[3], ft_n[3], q_rad[6];
};

// exact_arm: the arm's step without its three options (PumaParams' defaults: the factor held while
// the joints move less than 1 mrad, the bias by RNE every third step and extrapolated between;
// PlantParams' flange_every: the flange's kinematics every second arm step, extrapolated between).
std::vector<Sample> run(double step_s, double arm_step_s, bool exact_arm = false) {
  Plant pl;
  pl.p.step_s = step_s;
  pl.p.arm_step_s = arm_step_s;
  if (exact_arm) {
    pl.puma.p.mass_hold_rad = 0.0;
    pl.puma.p.bias_every = 1;
    pl.p.flange_every = 1;
  }
  pl.p.tremor_force_n = 0.0;
  pl.finger_intent.add({0.0, {0.0}, false});
  pl.finger_intent.set_sine({0.004}, 2.0, 0.2);  // 4 mm at 2 Hz
  pl.distal_intent.set_sine({0.003}, 3.0, 0.0);
  pl.hand_intent.add({0.0, {0.0, 0.0, 0.0}, false});
  pl.hand_intent.add({1.5, {0.02, -0.01, 0.01}, false});  // the hand pulls the grip 2.4 cm
  pl.reset(7);
  pl.set_arm_power(true);
  const Vec6 q0 = pl.puma.s.q_rad;
  exo::control::ExoTracker<double> exo_track;  // the firmware's tracking law
  exo_track.configure(exo::control::ExoTrackingParams{});
  exo_track.reset(pl.psd_error_m(), pl.exo.s.theta_rad);
  const auto per_tick = static_cast<int>(std::lround(1e-3 / step_s));
  std::vector<Sample> out;
  for (int k = 0; k < static_cast<int>(kRunS * 1000); ++k) {
    const double t = k * 1e-3;
    // The 1 kHz loop: a joint PD about a slow sine with gravity feed-forward (the plant's own
    // model, what a computed-torque hold does), through the TRC004's 12-bit codes.
    const Vec6& q = pl.puma.s.q_rad;
    const Vec6& qd = pl.puma.s.qd_radps;
    const Vec6 g = pl.puma.bias_nm(q, Vec6{});
    static constexpr double kp[6] = {400, 600, 300, 40, 40, 20}, kd[6] = {40, 60, 30, 2, 2, 1};
    for (unsigned j = 0; j < 6; ++j) {
      const double ref = q0[j] + 0.05 * std::sin(2 * kPi * 0.7 * t + j);
      const double tau = g[j] + kp[j] * (ref - q[j]) - kd[j] * qd[j];
      const double code = std::clamp(std::round(2048.0 + tau * rig::kPumaDacCountsPerNm[j]), 0.0, 4095.0);
      pl.set_puma_dac(j, static_cast<std::uint16_t>(code));
    }
    pl.set_ao_volts(rig::kAoCoil, 1.0 * std::sin(2 * kPi * 20 * t) / rig::kCoilAmpAPerVolt);  // 1 A at 20 Hz
    const auto tau_exo = exo_track.update(pl.exo.p.geom, pl.psd_error_m(), pl.exo.s.theta_rad,
                                          {pl.coil_force_n() * pl.p.coil_radius_m, 0.0});
    for (unsigned i = 0; i < 2; ++i) {
      const auto& x = pl.exo.p;
      const double nm_per_v = x.gear_ratio[i] * x.torque_const_nm_per_a[i] * x.amp_gain_v_per_v[i] / x.winding_ohm[i];
      pl.set_ao_volts(rig::kAoExoMotor[i], tau_exo[i] / nm_per_v);
    }
    for (int s = 0; s < per_tick; ++s) pl.step();
    V3 p6;
    double R[9], Jv[18];
    pl.puma.wrist(pl.puma.s.q_rad, p6, R, Jv);
    const auto ft = pl.ft_truth();
    Sample smp{pl.finger.s.pos_m, pl.distal.s.pos_m, pl.coil_force_n(), pl.exo.s.theta_rad[0], {p6.x, p6.y, p6.z},
               {ft[0], ft[1], ft[2]}, {}};
    for (unsigned j = 0; j < 6; ++j) smp.q_rad[j] = pl.puma.s.q_rad[j];
    out.push_back(smp);
  }
  return out;
}

struct Errors {
  double finger_m = 0, coil_n = 0, exo_rad = 0, tool_m = 0, ft_n = 0, q_rad = 0;
};

Errors compare(const std::vector<Sample>& a, const std::vector<Sample>& ref) {
  Errors e;
  for (std::size_t k = 0; k < std::min(a.size(), ref.size()); ++k) {
    e.finger_m = std::max({e.finger_m, std::fabs(a[k].finger_m - ref[k].finger_m), std::fabs(a[k].distal_m - ref[k].distal_m)});
    e.coil_n = std::max(e.coil_n, std::fabs(a[k].coil_n - ref[k].coil_n));
    e.exo_rad = std::max(e.exo_rad, std::fabs(a[k].exo_rad - ref[k].exo_rad));
    for (int i = 0; i < 3; ++i) {
      e.tool_m = std::max(e.tool_m, std::fabs(a[k].tool_m[i] - ref[k].tool_m[i]));
      e.ft_n = std::max(e.ft_n, std::fabs(a[k].ft_n[i] - ref[k].ft_n[i]));
    }
    for (int j = 0; j < 6; ++j) e.q_rad = std::max(e.q_rad, std::fabs(a[k].q_rad[j] - ref[k].q_rad[j]));
  }
  return e;
}

std::string g3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2g", v);
  return b;
}

TEST(SimSteps, TheArmsStepAddsLessThanTheFastStepAndLessThanATicksMotion) {
  const Plant defaults;
  const double fast = defaults.p.step_s, arm = defaults.p.arm_step_s;
  const auto ref = run(fast / 10, arm / 10, true);
  struct Row {
    const char* what;
    Errors e;
  };
  const Row rows[] = {
      {"default steps (fast 0.1 ms, arm 1 ms, factor held 1 mrad, bias every third step, flange every second)",
       compare(run(fast, arm), ref)},
      {"the fast step alone (arm at 0.1 ms, exact)", compare(run(fast, arm / 10, true), ref)},
      {"the arm's step alone (fast at 0.01 ms)", compare(run(fast / 10, arm), ref)},
      {"the arm's step alone, exact (mass_hold_rad 0, bias_every 1, flange_every 1)", compare(run(fast / 10, arm, true), ref)},
  };
  // One count of the sensor that sees each (context for the table): the PSD's ADC (12 bits over
  // +-10 V), the AT-AO-10 (12 bits over +-10 V) as coil force, the exoskeleton's encoder, the
  // finest PUMA encoder and it at 0.9 m from the base, the F/T's count.
  const double psd_m = 20.0 / 4096 * rig::kPsdMetresPerVolt[0];
  const double coil_n = 20.0 / 4096 * rig::kCoilAmpAPerVolt * rig::kCoilNPerA;
  double puma_rad = 1.0;
  for (double c : rig::kPumaRadPerCount) puma_rad = std::min(puma_rad, std::fabs(c));
  // How far the arm moves in one 1 ms tick at its fastest in the reference.
  double qd_max = 0, v_max = 0;
  for (std::size_t k = 1; k < ref.size(); ++k) {
    double v2 = 0;
    for (int j = 0; j < 6; ++j) qd_max = std::max(qd_max, std::fabs(ref[k].q_rad[j] - ref[k - 1].q_rad[j]) / 1e-3);
    for (int i = 0; i < 3; ++i) v2 += std::pow((ref[k].tool_m[i] - ref[k - 1].tool_m[i]) / 1e-3, 2);
    v_max = std::max(v_max, std::sqrt(v2));
  }
  std::string t =
      "| run (against both steps 10x finer) | finger, distal [m] | coil force [N] | exoskeleton theta1 [rad] | "
      "PUMA joints [rad] | tool (frame 6) [m] | F/T force [N] |\n|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    t += std::string("| ") + r.what + " | " + g3(r.e.finger_m) + " | " + g3(r.e.coil_n) + " | " + g3(r.e.exo_rad) +
         " | " + g3(r.e.q_rad) + " | " + g3(r.e.tool_m) + " | " + g3(r.e.ft_n) + " |\n";
    std::printf("%s: finger %.3g m, coil %.3g N, exo %.3g rad, joints %.3g rad, tool %.3g m, F/T %.3g N\n", r.what,
                r.e.finger_m, r.e.coil_n, r.e.exo_rad, r.e.q_rad, r.e.tool_m, r.e.ft_n);
  }
  t += "| one count of the sensor | " + g3(psd_m) + " (PSD) | " + g3(coil_n) + " (AO-10) | " +
       g3(rig::kExoRadPerCount[0]) + " (encoder) | " + g3(puma_rad) + " (encoder) | | " + g3(rig::kFtResolution[0]) +
       " |\n| the arm's motion in one 1 ms tick (reference, fastest) | | | | " + g3(qd_max * 1e-3) + " | " +
       g3(v_max * 1e-3) + " | |\n";
  // The arm's own step (with its options, held factor, extrapolated bias and flange, and exact) is never the
  // larger error where the haptics look (finger, coil, yoke, F/T), and it puts the arm off by less
  // than the arm moves in one tick (a time shift below the firmware's sampling).
  const Errors& fast_e = rows[1].e;
  for (int r = 2; r <= 3; ++r) {
    const Errors& arm_e = rows[r].e;
    EXPECT_LT(arm_e.finger_m, fast_e.finger_m) << rows[r].what;
    EXPECT_LT(arm_e.coil_n, fast_e.coil_n) << rows[r].what;
    EXPECT_LT(arm_e.exo_rad, fast_e.exo_rad) << rows[r].what;
    EXPECT_LT(arm_e.ft_n, fast_e.ft_n) << rows[r].what;
    EXPECT_LT(arm_e.q_rad, qd_max * 1e-3) << rows[r].what;
    EXPECT_LT(arm_e.tool_m, v_max * 1e-3) << rows[r].what;
  }
  // The fast step is first order (the coil's force sampled once per step): 10x finer, 10x less.
  EXPECT_LT(fast_e.finger_m, 2e-4);
  exo::test::check_generated_section("docs/sim.md", "sim-steps", t, "sim-steps-doc");
}

}  // namespace
#endif
