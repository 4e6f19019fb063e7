// The app's PUMA glue: what control_puma and supervise write for each supervisor state, and
// which faults it latches.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/app/puma.hpp"
#include "firmware/control/puma_control.hpp"

namespace puma = exo::control::puma;
using exo::Fault;
using exo::app::ActuatorFrame;
using exo::app::PumaApp;
using exo::app::SensorFrame;
using exo::app::Supervisor;
using puma::Vec6;

namespace {
SensorFrame at(const Vec6& q) {
  SensorFrame s;
  for (int i = 0; i < 6; ++i) s.puma_q_rad[static_cast<unsigned>(i)] = q[i];
  s.ft_valid = true;
  return s;
}
Vec6 tau(const ActuatorFrame& a) { return Eigen::Map<const Vec6>(a.puma_torque_nm.data()); }
Vec6 home() { return (Vec6() << 0.0, -0.35, 0.5, 0.0, 0.75, 0.0).finished(); }
}  // namespace

TEST(PumaApp, ReadyHoldsAgainstGravity) {
  static PumaApp p;
  Supervisor sup;
  sup.init_done();
  ActuatorFrame a;
  exo::app::puma_control(p, at(home()), sup, a, 3'000'000);
  // At rest on the hold position: the hold torque is the model's gravity.
  EXPECT_LT((tau(a) - puma::abbrev_gravity(home())).norm(), 1e-9);
  EXPECT_TRUE(a.arm_power_enable);
  EXPECT_FALSE(sup.safe_stop());
}

TEST(PumaApp, ActiveFollowsTheHandAndSafeStopRestoresTheHold) {
  static PumaApp p;
  Supervisor sup;
  sup.init_done();
  ASSERT_TRUE(sup.activate());
  ActuatorFrame a;
  SensorFrame s = at(home());
  std::uint64_t t = 0;
  exo::app::puma_control(p, s, sup, a, t += 3'000'000);  // engage: bias taken
  s.ft = {0.0, 0.0, 20.0, 0.0, 0.0, 0.0};                // the hand pushes
  for (int k = 0; k < 10; ++k) exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  EXPECT_GT((p.loop.reference().q - home()).norm(), 1e-5);  // the target moved
  EXPECT_FALSE(sup.safe_stop());
  // SAFE_STOP: supervise writes the safe frame, then the PUMA's hold torque goes back in.
  sup.latch(Fault::kHeartbeatLost);
  a = ActuatorFrame::safe();
  exo::app::puma_safe_stop(p, s, a);
  EXPECT_TRUE(a.arm_power_enable);
  EXPECT_GT(tau(a).norm(), 10.0);  // holding against gravity, not zero
  exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  EXPECT_LT((p.loop.reference().q - home()).norm(), 1e-12);  // holds where it is
}

TEST(PumaApp, NonFiniteJointsLatchAndBrake) {
  static PumaApp p;
  Supervisor sup;
  sup.init_done();
  Vec6 q = home();
  q[1] = std::nan("");
  ActuatorFrame a;
  exo::app::puma_control(p, at(q), sup, a, 3'000'000);
  EXPECT_TRUE(sup.faults().has(Fault::kPumaLimit));
  EXPECT_FALSE(a.arm_power_enable);
  EXPECT_EQ(tau(a), Vec6::Zero());
}

TEST(PumaApp, RefusedFtReadingsLatchAfterThree) {
  static PumaApp p;
  Supervisor sup;
  sup.init_done();
  ASSERT_TRUE(sup.activate());
  ActuatorFrame a;
  SensorFrame s = at(home());
  std::uint64_t t = 0;
  exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  s.ft_valid = false;
  exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  EXPECT_FALSE(sup.safe_stop());
  exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  EXPECT_TRUE(sup.faults().has(Fault::kFtSensor));
}

TEST(PumaApp, UnreachableTargetIsCountedAndHeld) {
  static PumaApp p;
  Supervisor sup;
  sup.init_done();
  ASSERT_TRUE(sup.activate());
  puma::AdmittanceConfig slow;
  // Slow enough that even a perfect arm stays under the joint speed limit near the singularity
  // (qd ~ v / sigma_min <= 0.01 / 0.02 rad/s).
  slow.velocity_max_mps = puma::Vec3::Constant(0.01);
  p.configure(slow);
  ActuatorFrame a;
  // Bent towards stretched out: pulling outward drives the target to the elbow singularity.
  Vec6 q;
  q << 0.0, -0.35, 1.3, 0.0, 0.75, 0.0;
  SensorFrame s = at(q);
  std::uint64_t t = 0;
  exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  const puma::Pose pose = puma::forward(q);
  const puma::Vec3 fs = pose.R.transpose() * (pose.p.normalized() * 30.0);  // pull away from the base
  for (int k = 0; k < 10000 && p.kin_faults == 0u; ++k) {
    s = at(p.loop.reference().q);  // a perfect arm follows its reference
    s.ft = {fs.x(), fs.y(), fs.z(), 0.0, 0.0, 0.0};
    exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  }
  EXPECT_GT(p.kin_faults, 0u);
  EXPECT_FALSE(sup.safe_stop()) << "overspeed " << p.overspeed_faults << " limit " << p.limit_faults << " ft "
                                << p.ft_faults << " qd " << p.loop.velocity().transpose();
  EXPECT_TRUE(tau(a).allFinite());
  EXPECT_TRUE(p.loop.reference().q.allFinite());
  EXPECT_EQ(p.loop.reference().qd, Vec6::Zero());  // held at rest
  const puma::SingularityMargins m = puma::singularity_margins(p.loop.reference().q);
  EXPECT_GT(m.arm_sigma_min_m, 0.5 * puma::kArmSigmaMin_m);  // stopped at the edge, not past it
}

// Eq. 5.1's y_puma is the arm's motion, not its absolute height: 0 at the first reading whatever
// the arm's height, then exactly the change of the frame 6 origin's z. (The haptics glue takes it
// relative to the activation.)
TEST(PumaApp, RenderedAxisIsTheMotionNotTheHeight) {
  static PumaApp p;
  Supervisor sup;
  sup.init_done();
  ActuatorFrame a;
  std::uint64_t t = 0;
  exo::app::puma_control(p, at(home()), sup, a, t += 3'000'000);
  const double z0 = puma::forward(home()).p.z();
  ASSERT_GT(std::fabs(z0), 0.1);  // the absolute height would put the finger far off the scene
  EXPECT_EQ(p.axis_motion_m(), 0.0);
  ASSERT_TRUE(sup.activate());  // the first ACTIVE call engages: still 0
  exo::app::puma_control(p, at(home()), sup, a, t += 3'000'000);
  EXPECT_EQ(p.axis_motion_m(), 0.0);
  Vec6 q = home();
  q[1] -= 0.01;  // the shoulder lifts the arm a little
  exo::app::puma_control(p, at(q), sup, a, t += 3'000'000);
  EXPECT_NEAR(p.axis_motion_m(), puma::forward(q).p.z() - z0, 1e-12);
  EXPECT_GT(std::fabs(p.axis_motion_m()), 1e-3);
}
