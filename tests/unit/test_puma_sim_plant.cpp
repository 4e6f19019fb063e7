// The PUMA controller closed around the sim board's plant (boards/sim/plant: its own PUMA
// dynamics with friction, the hand's impedance on the grip, the F/T sensor with noise, the
// TRC004's DAC quantisation through the rig's scale factors). The controller runs every 3 ms,
// the plant at its 10 kHz. Same three checks as the dissertation's Fig. 3-12, 3-13 and 2-14.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "boards/sim/plant/plant.hpp"
#include "firmware/control/puma_loop.hpp"
#include "firmware/rig/rig.hpp"
#include "tests/support/puma_circle.hpp"

namespace puma = exo::control::puma;
namespace sim = exo::sim;
using puma::Vec3;
using puma::Vec6;

namespace {

constexpr int kStepsPerControl = 30;  // 3 ms of 0.1 ms plant steps
constexpr double kDt = 3e-3;

Vec6 home() { return exo::test::puma_home(); }

struct Rig {
  sim::Plant plant;
  explicit Rig(const Vec6& q0) {
    for (int i = 0; i < 6; ++i) plant.puma.s.q_rad[static_cast<unsigned>(i)] = q0[i];
    plant.reset(7);
    plant.set_arm_power(true);
  }
  Vec6 q() const { return Eigen::Map<const Vec6>(plant.puma.s.q_rad.data()); }
  Vec3 tool() const { return puma::forward(q()).p; }
  // Torque to TRC004 DAC codes exactly as write_puma does with the rig's scale.
  void command(const Vec6& tau) {
    for (unsigned j = 0; j < 6; ++j) {
      const double code = 2048.0 + std::round(tau[j] * exo::rig::kPumaDacCountsPerNm[j]);
      plant.set_puma_dac(j, static_cast<std::uint16_t>(std::clamp(code, 0.0, 4095.0)));
    }
  }
  void run_period() {
    for (int k = 0; k < kStepsPerControl; ++k) plant.step();
  }
};

void hand_keys(sim::Plant& p, std::initializer_list<std::pair<double, Vec3>> keys) {
  for (const auto& [t, v] : keys) p.hand_intent.add({t, {v.x(), v.y(), v.z()}, false});
}

}  // namespace

TEST(PumaOnSimPlant, FiveKgMassLiftedAndHeldWeighs49N) {
  Rig rig(home());
  // The hand (300 N/m) rises 0.25 m over 1 s and stays: the grip settles where it carries m g.
  hand_keys(rig.plant, {{0.0, Vec3::Zero()}, {1.0, Vec3(0, 0, 0.25)}, {6.0, Vec3(0, 0, 0.25)}});
  puma::PumaLoopConfig cfg;
  cfg.admittance.mass_kg = Vec3::Constant(5.0);
  cfg.admittance.gravity_z_mps2 = -puma::kGravity_mps2;
  cfg.admittance.mass_damping_n_s_per_m = Vec3::Constant(20.0);  // the hand alone damps too little
  puma::PumaLoop loop(cfg);
  ASSERT_TRUE(loop.engage(rig.q(), rig.plant.ft_reading()));
  const Vec3 x0 = rig.tool();
  double fz_sum = 0.0;
  int n = 0, faults = 0;
  for (int k = 0; k < 2000; ++k) {  // 6 s
    const puma::PumaLoopOutput out = loop.step(rig.q(), rig.plant.ft_reading(), true, kDt);
    faults += out.fault();
    rig.command(out.tau_nm);
    rig.run_period();
    if (k * kDt >= 5.0) {
      fz_sum += rig.plant.grip_force_n().z;
      ++n;
    }
  }
  const double fz = fz_sum / n;
  std::printf("sim plant: steady hand force %.3f N (49.05 N), lift %.3f m\n", fz, rig.tool().z() - x0.z());
  EXPECT_NEAR(fz, 49.05, 0.02 * 49.05);
  EXPECT_GT(rig.tool().z() - x0.z(), 0.05);
  EXPECT_EQ(faults, 0);
}

TEST(PumaOnSimPlant, TenKgMassStopsAtTheWall) {
  Rig rig(home());
  hand_keys(rig.plant, {{0.0, Vec3::Zero()}, {3.0, Vec3(0, 0.3, 0)}, {5.0, Vec3(0, 0.3, 0)}});
  puma::PumaLoopConfig cfg;
  cfg.admittance.mass_kg = Vec3::Constant(10.0);
  cfg.admittance.mass_damping_n_s_per_m = Vec3::Constant(20.0);
  cfg.admittance.wall_count = 1;
  cfg.admittance.walls[0].normal = Vec3::UnitY();
  cfg.admittance.walls[0].offset_m = 0.1;
  puma::PumaLoop loop(cfg);
  ASSERT_TRUE(loop.engage(rig.q(), rig.plant.ft_reading()));
  const Vec3 x0 = rig.tool();
  double y_max = -1.0;
  int faults = 0;
  for (int k = 0; k < 1667; ++k) {  // 5 s
    const puma::PumaLoopOutput out = loop.step(rig.q(), rig.plant.ft_reading(), true, kDt);
    faults += out.fault();
    rig.command(out.tau_nm);
    rig.run_period();
    y_max = std::max(y_max, rig.tool().y() - x0.y());
  }
  const double y_end = rig.tool().y() - x0.y();
  std::printf("sim plant: wall at 0.1 m: max y %.4f m, final y %.4f m, hand force %.1f N\n", y_max, y_end,
              rig.plant.grip_force_n().y);
  EXPECT_NEAR(y_end, 0.1, 0.005);
  EXPECT_LT(y_max, 0.105);
  EXPECT_GT(rig.plant.grip_force_n().y, 40.0);  // still pushing; the wall holds
  EXPECT_EQ(faults, 0);
}

namespace {

puma::JointRef circle_ref(double t, const Vec6& q_prev) {
  bool ok = false;
  const puma::JointRef ref = exo::test::puma_circle_ref(t, q_prev, &ok);
  EXPECT_TRUE(ok);
  return ref;
}

double circle_rms(puma::CtMode mode) {
  const Vec6 q0 = circle_ref(0.0, home()).q;
  Rig rig(q0);
  rig.plant.hand.stiffness_npm = {};  // free space: nobody holds the grip
  rig.plant.hand.damping_nspm = {};
  puma::PumaLoopConfig cfg;
  cfg.ct.mode = mode;
  puma::PumaLoop loop(cfg);
  Vec6 q_ref = q0;
  double se = 0.0;
  int n = 0;
  for (int k = 0; k < 1000; ++k) {  // 3 s, 3 revolutions
    const double t = k * kDt;
    const puma::JointRef ref = circle_ref(t, q_ref);
    q_ref = ref.q;
    rig.command(loop.track(ref, rig.q(), kDt).tau_nm);
    rig.run_period();
    if (t >= 1.0) {
      se += (rig.tool() - puma::forward(circle_ref(t + kDt, q_ref).q).p).squaredNorm();
      ++n;
    }
  }
  return std::sqrt(se / n);
}

}  // namespace

TEST(PumaOnSimPlant, CircleComputedTorqueBeatsJointPdFiveTimes) {
  const double ct = circle_rms(puma::CtMode::kComputedTorqueAbbrev);
  const double pd = circle_rms(puma::CtMode::kJointPd);
  const double pdg = circle_rms(puma::CtMode::kJointPdGravity);
  std::printf("sim plant circle RMS: CT abbrev %.5f m, joint PD %.5f m (%.1fx), PD + gravity %.5f m (%.1fx)\n", ct, pd,
              pd / ct, pdg, pdg / ct);
  EXPECT_GT(pd / ct, 5.0);
}
