// The app's PUMA glue: what control_puma and supervise write for each supervisor state, and
// which faults it latches.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/app/puma.hpp"
#include "firmware/control/admission.hpp"
#include "firmware/control/puma_control.hpp"
#include "firmware/rig/rig.hpp"

namespace puma = exo::control::puma;
using exo::Fault;
using exo::app::ActuatorFrame;
using exo::app::PumaApp;
using exo::app::PumaMode;
using exo::app::PumaModeInputs;
using exo::app::SupervisorState;
using exo::app::SensorFrame;
using exo::app::Supervisor;
using puma::Vec6;

namespace {
SensorFrame at(const Vec6& q) {
  SensorFrame s;
  for (int i = 0; i < 6; ++i) s.puma_q_rad[static_cast<unsigned>(i)] = q[i];
  s.ft_valid = true;
  s.arm_power_on = true;  // the arm's power is on (the TRC004's POWER_ON)
  return s;
}
Vec6 tau(const ActuatorFrame& a) { return Eigen::Map<const Vec6>(a.puma_torque_nm.data()); }
Vec6 home() { return (Vec6() << 0.0, -0.35, 0.5, 0.0, 0.75, 0.0).finished(); }
}  // namespace

// Arm power that never came on (the arm switched off: an exoskeleton-only session) is no fault:
// the hold follows the measured pose, even ACTIVE (nothing runs off), and when the power comes on
// the arm is held where it is. Power that came on and is then reported off kPumaPowerOffReads
// times in a row is "PUMA arm power lost" (an e-stop); the arm then stays unpowered until the
// operator's reset.
TEST(PumaApp, ArmPowerNeverOnHoldsAndADropLatches) {
  static PumaApp p;
  Supervisor sup;
  sup.init_done();
  ASSERT_TRUE(sup.activate());
  ActuatorFrame a;
  SensorFrame s = at(home());
  std::uint64_t t = 0;
  Vec6 q = home();
  for (int k = 0; k < 300; ++k) {  // 0.9 s
    q[0] += 1e-4;                 // the unpowered arm moved by hand
    s = at(q);
    s.arm_power_on = false;         // switched off
    s.ft = {0, 0, 30.0, 0, 0, 0};   // and somebody pushes the grip
    exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  }
  EXPECT_FALSE(sup.safe_stop()) << "power never on: no fault";
  EXPECT_EQ(p.mode, PumaMode::kUnpowered);
  EXPECT_EQ(p.power_off_reads, 299u);  // counted (the first period only asks for the power)
  EXPECT_LT((p.loop.reference().q - q).norm(), 1e-12);  // the hold is where the arm is
  EXPECT_TRUE(a.arm_power_enable);                       // still asked for
  s.arm_power_on = true;  // switched on: held where it is, then the admittance engages from there
  exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  EXPECT_LT((p.loop.reference().q - q).norm(), 1e-9);
  EXPECT_EQ(p.mode, PumaMode::kAdmittance);
  for (int k = 0; k < 20; ++k) exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  s.arm_power_on = false;  // the e-stop
  for (unsigned k = 0; k + 1 < exo::rig::kPumaPowerOffReads; ++k) exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  EXPECT_FALSE(sup.safe_stop()) << "one read short";
  exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  EXPECT_TRUE(sup.safe_stop());
  EXPECT_EQ(sup.first_cause(), Fault::kPumaPowerLost);
  EXPECT_FALSE(a.arm_power_enable);
  // The e-stop released: the arm stays unpowered on its brakes until the operator's reset.
  s.arm_power_on = true;
  exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  EXPECT_FALSE(a.arm_power_enable);
  EXPECT_EQ(tau(a), Vec6::Zero());
  EXPECT_EQ(p.mode, PumaMode::kBraked);
  ASSERT_TRUE(sup.clear_and_ready());
  exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  EXPECT_EQ(p.mode, PumaMode::kHold);
  EXPECT_TRUE(a.arm_power_enable);
  EXPECT_LT((tau(a) - puma::abbrev_gravity(q)).norm(), 1e-9);  // holding where it is
}

// The transition function, rule by rule (the glue's behaviour per mode: the tests around it).
TEST(PumaApp, TheModeTransitionFunction) {
  PumaModeInputs active;
  active.state = SupervisorState::kActive;
  active.pose_valid = active.pose_in_range = active.arm_power_on = active.power_seen_on = true;
  const auto next = [](PumaMode m, PumaModeInputs in) { return exo::app::puma_next_mode(m, in); };
  EXPECT_EQ(next(PumaMode::kStart, active), PumaMode::kAdmittance);
  PumaModeInputs in = active;
  in.circle = true;
  EXPECT_EQ(next(PumaMode::kHold, in), PumaMode::kCircle);
  for (SupervisorState st : {SupervisorState::kInit, SupervisorState::kReady, SupervisorState::kSafeStop}) {
    in = active;
    in.state = st;
    EXPECT_EQ(next(PumaMode::kAdmittance, in), PumaMode::kHold) << exo::app::to_string(st);
  }
  in = active;
  in.pose_in_range = false;  // latches kPumaLimit this period
  EXPECT_EQ(next(PumaMode::kAdmittance, in), PumaMode::kHold);
  in.pose_valid = false;
  EXPECT_EQ(next(PumaMode::kAdmittance, in), PumaMode::kHold);
  in = active;
  in.arm_power_on = in.power_seen_on = false;  // never powered: followed, even ACTIVE
  EXPECT_EQ(next(PumaMode::kStart, in), PumaMode::kUnpowered);
  in.power_seen_on = true;  // it was on: not "never", so ACTIVE runs (the power watch latches)
  EXPECT_EQ(next(PumaMode::kUnpowered, in), PumaMode::kAdmittance);
  in = active;
  in.state = SupervisorState::kSafeStop;
  in.power_lost = true;
  EXPECT_EQ(next(PumaMode::kAdmittance, in), PumaMode::kBraked);
  in.power_lost = false;
  EXPECT_EQ(next(PumaMode::kBraked, in), PumaMode::kBraked);  // until the reset
  in.state = SupervisorState::kReady;
  EXPECT_EQ(next(PumaMode::kBraked, in), PumaMode::kHold);
}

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
  sup.report(Fault::kHeartbeatLost);
  a = ActuatorFrame::safe();
  exo::app::puma_safe_stop(p, s, sup, a);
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

// The board is the one place for the PUMA's figures: after the first control step the app runs
// with the rig's torque, speed and joint limits, not the control law's defaults.
TEST(PumaApp, RunsWithTheRigsLimits) {
  static PumaApp p;
  Supervisor sup;
  sup.init_done();
  ActuatorFrame a;
  exo::app::puma_control(p, at(home()), sup, a, 3'000'000);
  const puma::CtConfig& ct = p.loop.controller().config();
  for (unsigned i = 0; i < 6; ++i) {
    EXPECT_EQ(ct.torque_max_nm[i], exo::rig::kPumaTorqueLimitNm[i]) << i;
    EXPECT_EQ(ct.velocity_max_radps[i], exo::rig::kPumaVelocityLimitRadS[i]) << i;
    EXPECT_EQ(p.loop.limits().min_rad[i], exo::rig::kPumaJointMinRad[i]) << i;
    EXPECT_EQ(p.loop.limits().max_rad[i], exo::rig::kPumaJointMaxRad[i]) << i;
  }
  for (unsigned i = 0; i < 3; ++i)
    EXPECT_LE(p.loop.admittance().config().velocity_max_mps[i], exo::rig::kPumaToolSpeedLimitMps[i]) << i;
  // A pose inside the rig's joint 2 range but outside the model's default (+-110 deg) is a valid
  // admittance target: the IK uses the rig's range.
  Vec6 q = home();
  q[1] = -2.0;  // -115 deg: the upper arm tilted back
  ASSERT_LT(q[1], puma::kJointMin_rad[1]);
  ASSERT_GT(q[1], exo::rig::kPumaJointMinRad[1]);
  Vec6 out;
  puma::JointTrig t;
  EXPECT_EQ(puma::inverse_nearest(puma::forward(q), q, out, t, p.loop.limits()), puma::KinFault::kNone);
  EXPECT_LT((out - q).norm(), 1e-9);
  // With the model's default range the same pose is refused or reached by another arm
  // configuration (a jump of the reference).
  const puma::KinFault f = puma::inverse_nearest(puma::forward(q), q, out, t, puma::JointLimits{});
  EXPECT_TRUE(f == puma::KinFault::kJointLimit || (out - q).cwiseAbs().maxCoeff() > 0.5) << out.transpose();
  // A measured pose there is not a limit fault either.
  exo::app::puma_control(p, at(q), sup, a, 6'000'000);
  EXPECT_FALSE(sup.faults().has(Fault::kPumaLimit));
  // A configured speed beyond the rig's tool speed is capped.
  puma::AdmittanceConfig fast;
  fast.velocity_max_mps = puma::Vec3::Constant(5.0);
  p.configure(fast);
  for (unsigned i = 0; i < 3; ++i)
    EXPECT_EQ(p.loop.admittance().config().velocity_max_mps[i], exo::rig::kPumaToolSpeedLimitMps[i]) << i;
}

namespace {
exo::control::Scene mass_scene(double kg, double wall_ny) {
  exo::control::Scene s{};
  s.count = 1;
  s.prims[0].kind = exo::control::PrimitiveKind::kMass;
  s.prims[0].mass.mass_kg = kg;
  s.prims[0].mass.b_nspm = 4.0;
  s.prims[0].mass.gravity_mps2 = -9.81;
  s.prims[0].mass.max_speed_mps = 0.8;
  s.prims[0].mass.wall_ny = wall_ny;
  s.prims[0].mass.wall_offset_m = 0.05;
  return s;
}
}  // namespace

// The scene's mass becomes the admittance; a swap while engaged keeps the virtual object's
// motion (restarted from the current target) and the F/T bias; no mass: the base again.
TEST(PumaApp, SceneMassBecomesTheAdmittance) {
  static PumaApp p;
  Supervisor sup;
  sup.init_done();
  ASSERT_TRUE(sup.activate());
  const exo::control::Scene s1 = mass_scene(5.0, 0.0);
  exo::app::puma_follow_scene(p, &s1, 1);
  ActuatorFrame a;
  SensorFrame s = at(home());
  std::uint64_t t = 0;
  exo::app::puma_control(p, s, sup, a, t += 3'000'000);  // engage
  const puma::AdmittanceConfig& cfg = p.loop.admittance().config();
  EXPECT_EQ(cfg.mass_kg, puma::Vec3::Constant(5.0));
  EXPECT_EQ(cfg.mass_damping_n_s_per_m, puma::Vec3::Constant(4.0));
  EXPECT_EQ(cfg.gravity_z_mps2, -9.81);
  EXPECT_EQ(cfg.velocity_max_mps, puma::Vec3(0.8, 0.8, 0.5));  // z: the rig's 0.5 m/s
  EXPECT_EQ(cfg.wall_count, 0);
  // Nobody holds it: it falls (a perfect arm follows the reference).
  for (int k = 0; k < 20; ++k) {
    s = at(p.loop.reference().q);
    exo::app::puma_control(p, s, sup, a, t += 3'000'000);
  }
  const puma::Vec3 v_before = p.loop.admittance().target().v;
  EXPECT_LT(v_before.z(), -0.3);
  // A 10 kg mass with a wall along +y swapped in mid-fall: same velocity, new mass, the wall.
  const exo::control::Scene s2 = mass_scene(10.0, 1.0);
  exo::app::puma_follow_scene(p, &s2, 2);
  EXPECT_EQ(cfg.mass_kg, puma::Vec3::Constant(10.0));
  ASSERT_EQ(cfg.wall_count, 1);
  EXPECT_EQ(cfg.walls[0].normal, puma::Vec3::UnitY());
  EXPECT_FALSE(cfg.walls[0].reaction);
  EXPECT_LT((p.loop.admittance().target().v - v_before).norm(), 1e-12);
  // The same generation again changes nothing; a scene without a mass brings the base back.
  exo::app::puma_follow_scene(p, &s2, 2);
  EXPECT_EQ(p.scene_masses, 2u);
  exo::control::Scene none{};
  exo::app::puma_follow_scene(p, &none, 3);
  EXPECT_EQ(cfg.mass_kg, p.base.mass_kg);
  EXPECT_EQ(cfg.gravity_z_mps2, 0.0);
  EXPECT_EQ(cfg.wall_count, 0);
}

// The scene's mode picks the admittance law and its parameter; the admission's arm model uses the
// controller's own outer-loop gains.
TEST(PumaApp, SceneModeSelectsTheAdmittanceLaw) {
  exo::control::MassParams m{};
  const puma::AdmittanceConfig base{};
  m.mode = exo::control::MassMode::kVelocity;
  m.rate_b_nspm = 400.0;
  puma::AdmittanceConfig cfg = exo::app::admittance_for_mass(m, base, nullptr, nullptr);
  EXPECT_EQ(cfg.mode, puma::AdmittanceMode::kVelocity);
  EXPECT_EQ(cfg.damping_n_s_per_m, puma::Vec3::Constant(400.0));
  m.mode = exo::control::MassMode::kPosition;
  m.k_npm = 2e4;
  cfg = exo::app::admittance_for_mass(m, base, nullptr, nullptr);
  EXPECT_EQ(cfg.mode, puma::AdmittanceMode::kPosition);
  EXPECT_EQ(cfg.stiffness_n_per_m, puma::Vec3::Constant(2e4));
  m.mode = exo::control::MassMode::kDualLoop;
  m.force_divider = 4.0;
  cfg = exo::app::admittance_for_mass(m, base, nullptr, nullptr);
  EXPECT_EQ(cfg.mode, puma::AdmittanceMode::kPositionDualLoop);
  EXPECT_EQ(cfg.force_divider, 4);
  m.mode = exo::control::MassMode::kAcceleration;
  EXPECT_EQ(exo::app::admittance_for_mass(m, base, nullptr, nullptr).mode, puma::AdmittanceMode::kAcceleration);
  const exo::control::PumaArmModel arm{};
  const puma::CtConfig ct{};
  EXPECT_EQ(arm.kp_per_s2, ct.kp_per_s2[0]);
  EXPECT_EQ(arm.kv_per_s, ct.kv_per_s[0]);
  EXPECT_TRUE((ct.kp_per_s2.array() == arm.kp_per_s2).all() && (ct.kv_per_s.array() == arm.kv_per_s).all());
}

// The scene's rotation fields (eq. 3.5): inertia > 0 turns the rotational admittance on with the
// scene's damping, its angular speed capped by the rig's; inertia 0 holds the orientation.
TEST(PumaApp, SceneInertiaTurnsTheRotationalAdmittanceOn) {
  exo::control::Scene s = mass_scene(5.0, 0.0);
  bool raised = false, capped = false;
  puma::AdmittanceConfig cfg = exo::app::admittance_for_mass(s.prims[0].mass, {}, &raised, &capped);
  EXPECT_FALSE(cfg.rotation);
  s.prims[0].mass.inertia_kgm2 = 0.08;
  s.prims[0].mass.angular_b_nms = 0.3;
  s.prims[0].mass.max_angular_speed_radps = 3.5;
  capped = false;
  cfg = exo::app::admittance_for_mass(s.prims[0].mass, {}, &raised, &capped);
  EXPECT_TRUE(cfg.rotation);
  EXPECT_EQ(cfg.inertia_kgm2, puma::Vec3::Constant(0.08));
  EXPECT_EQ(cfg.angular_damping_nm_s_per_rad, 0.3);
  EXPECT_EQ(cfg.angular_velocity_max_radps, exo::rig::kPumaToolAngularSpeedLimitRadS);  // 3.5 capped to 2
  EXPECT_TRUE(capped);
  // Below the scene limit (only a scene that skipped validation): not turned on.
  s.prims[0].mass.inertia_kgm2 = 1e-4;
  EXPECT_FALSE(exo::app::admittance_for_mass(s.prims[0].mass, {}, nullptr, nullptr).rotation);
  s.prims[0].mass.inertia_kgm2 = std::nan("");
  EXPECT_FALSE(exo::app::admittance_for_mass(s.prims[0].mass, {}, nullptr, nullptr).rotation);
}

// A mass below the PUMA's minimum (only reachable by a scene that skipped admission) is raised
// to it; a non-finite field never reaches the admittance.
TEST(PumaApp, AbsurdMassIsRaisedToTheMinimum) {
  bool raised = false, capped = false;
  const exo::control::Scene s = mass_scene(0.01, 0.0);
  const puma::AdmittanceConfig cfg = exo::app::admittance_for_mass(s.prims[0].mass, {}, &raised, &capped);
  EXPECT_TRUE(raised);
  EXPECT_TRUE(capped);
  EXPECT_EQ(cfg.mass_kg, puma::Vec3::Constant(exo::control::kMinAdmittanceMassKg));
  exo::control::MassParams bad = s.prims[0].mass;
  bad.mass_kg = std::nan("");
  bad.gravity_mps2 = std::nan("");
  const puma::AdmittanceConfig c2 = exo::app::admittance_for_mass(bad, {}, &raised, nullptr);
  EXPECT_TRUE(raised);
  EXPECT_TRUE(c2.mass_kg.allFinite());
  EXPECT_EQ(c2.gravity_z_mps2, 0.0);
}

// The PUMA response watch (fault 15) between readings at their measured times: the arm falling
// under gravity with no torque (the fastest acceleration the model allows but for the motors) and
// a reading 31 ms late (a late wake on a loaded CPU) are no jump; the fault scenario's 64-count
// slip of joint 2 in one 3 ms period is, and it brakes the arm (fault table). Unarmed (arm power
// off) the watch holds no history; after a clear it starts afresh.
TEST(PumaApp, ResponseWatchTripsOnAnEncoderJumpAndNotOnALateRead) {
  const double g = puma::abbrev_gravity(home()).cwiseAbs().maxCoeff();
  ASSERT_GT(g, 10.0);
  const Vec6 qdd = puma::abbrev_mass_matrix(home()).inverse() * (-puma::abbrev_gravity(home()));  // free fall
  auto run = [&](int periods, double late_at_s, std::int32_t slip_counts, bool armed) {
    exo::app::PumaResponseWatch w;
    puma::JointMemo memo;
    Supervisor sup;
    sup.init_done();
    double t = 0.0;
    std::uint64_t ns = 1'000'000;
    for (int k = 0; k < periods; ++k) {
      const double dt = (late_at_s > 0 && std::fabs(t - late_at_s) < 1e-9) ? 0.031 : 0.003;
      t += dt;
      ns += static_cast<std::uint64_t>(dt * 1e9 + 0.5);
      Vec6 q = home() + 0.5 * qdd * t * t;
      if (slip_counts && k >= periods / 2) q[1] += slip_counts * exo::rig::kPumaRadPerCount[1];
      exo::app::watch_puma_response(w, q, ns, armed, sup, memo);
      if (sup.safe_stop()) break;
    }
    return std::pair{sup.first_cause(), w.max_ratio};
  };
  const auto [fall, fall_ratio] = run(30, 0.0, 0, true);
  EXPECT_EQ(fall, Fault::kCount);
  EXPECT_LT(fall_ratio, 0.6) << "free fall uses at most half the bound";
  EXPECT_EQ(run(30, 0.03, 0, true).first, Fault::kCount) << "a 31 ms late read";
  EXPECT_EQ(run(30, 0.0, 64, true).first, Fault::kPumaResponse);
  EXPECT_EQ(run(30, 0.0, 64, false).first, Fault::kCount) << "unpowered: not watched";
  EXPECT_EQ(exo::fault_info(Fault::kPumaResponse).puma, exo::PumaStop::kBrake);
}

// The torque residual (a momentum observer on the abbreviated model, puma.hpp) of an arm at rest
// whose DAC holds the gravity torque it was last written: 0 while the command is that torque; a
// command 1.5x the threshold off it on one joint (the DAC ignoring its writes) latches "PUMA
// response" when the first-order filter (K_O) passes the threshold, the reading n with
// 1 - exp(-K_O n dt) > 1 / 1.5, n = ceil(ln 3 / (K_O dt)) = 19 readings at dt = 3 ms; never
// unarmed or without a valid F/T reading; a 31 ms late read at rest is no residual.
TEST(PumaApp, TorqueResidualOfAnIgnoredTorqueCommand) {
  const Vec6 q = home();
  const Vec6 g = puma::abbrev_gravity(q);
  auto run = [&](unsigned joint, double off_nm, bool armed, bool ft_valid, double late_at_s) {
    exo::app::PumaResidualWatch w;
    puma::JointMemo memo;
    Supervisor sup;
    sup.init_done();
    std::uint64_t ns = 1'000'000;
    const std::array<double, 6> ft{};
    double t = 0.0;
    for (int k = 0; k < 200; ++k) {
      const double dt = (late_at_s > 0 && std::fabs(t - late_at_s) < 1e-9) ? 0.031 : 0.003;
      t += dt;
      ns += static_cast<std::uint64_t>(dt * 1e9 + 0.5);
      Vec6 tau = g;
      if (k >= 10) tau[joint] += off_nm;  // from the 11th reading the command departs
      exo::app::watch_puma_residual(w, q, ns, tau, ft, ft_valid, puma::Mat3::Identity(), armed, sup, memo);
      if (sup.safe_stop()) return std::pair{sup.first_cause(), k - 10};
    }
    return std::pair{sup.first_cause(), -1};
  };
  EXPECT_EQ(run(1, 0.0, true, true, 0.0).first, Fault::kCount) << "the command the arm gets: no residual";
  EXPECT_EQ(run(1, 0.0, true, true, 0.03).first, Fault::kCount) << "a 31 ms late read at rest";
  const double dt = 0.003;
  const int n = static_cast<int>(std::ceil(std::log(3.0) / (exo::app::kPumaResidualGainPerS * dt)));
  EXPECT_EQ(n, 19);
  for (unsigned j = 0; j < 6; ++j) {
    // The command written at reading k acts from reading k + 1 on (tau_written: the previous one's).
    const auto [cause, k] = run(j, 1.5 * exo::app::kPumaResidualNm[j], true, true, 0.0);
    EXPECT_EQ(cause, Fault::kPumaResponse) << j;
    EXPECT_GE(k, n - 1) << j;
    EXPECT_LE(k, n + 1) << j;
    EXPECT_EQ(run(j, 0.9 * exo::app::kPumaResidualNm[j], true, true, 0.0).first, Fault::kCount) << j << ": under it";
  }
  EXPECT_EQ(run(2, 30.0, false, true, 0.0).first, Fault::kCount) << "unpowered: not watched";
  EXPECT_EQ(run(2, 30.0, true, false, 0.0).first, Fault::kCount) << "the hand's wrench unknown: not watched";
}

// The encoder against its pot (fault 15, watch_puma_pot): a joint whose pot reads over
// kPumaPotToleranceV from its encoder's angle on kPumaPotReadings of its readings in a row is
// reported on the last of them, on every joint; 0.9x the tolerance never; a reading in between
// that agrees restarts the streak; unpowered, nothing; the other joints' readings do not count.
TEST(PumaApp, PotDisagreeingWithItsEncoderLatchesPumaResponse) {
  const Vec6 q = home();
  for (unsigned j = 0; j < 6; ++j) {
    for (double factor : {1.1, 0.9}) {
      Supervisor sup;
      sup.init_done();
      exo::app::PumaPotWatch w;
      const double v = exo::rig::pot_volts(j, q[j]) + factor * exo::app::kPumaPotToleranceV;
      unsigned n = 0;
      for (; n < 20 && !sup.safe_stop(); ++n) {
        const unsigned other = (j + 1) % 6;
        if (n == 1)
          EXPECT_FALSE(exo::app::watch_puma_pot(w, q, static_cast<std::uint8_t>(other), exo::rig::pot_volts(other, q[other]), false, true, sup));
        else exo::app::watch_puma_pot(w, q, static_cast<std::uint8_t>(j), v, false, true, sup);
      }
      if (factor > 1.0) {
        EXPECT_EQ(n, exo::app::kPumaPotReadings + 1) << "joint " << j;  // the other joint's reading in between
        EXPECT_EQ(sup.first_cause(), Fault::kPumaResponse) << "joint " << j;
        EXPECT_EQ(w.trips.n, 1u);
      } else {
        EXPECT_FALSE(sup.safe_stop()) << "joint " << j;
        EXPECT_EQ(w.mismatches.n, 0u);
      }
    }
  }
  Supervisor sup;
  sup.init_done();
  exo::app::PumaPotWatch w;
  const double bad = exo::rig::pot_volts(0, q[0]) + 2.0 * exo::app::kPumaPotToleranceV;
  for (int k = 0; k < 10; ++k) {
    exo::app::watch_puma_pot(w, q, 0, bad, false, true, sup);
    exo::app::watch_puma_pot(w, q, 0, exo::rig::pot_volts(0, q[0]), false, true, sup);  // agrees: streak restarts
    exo::app::watch_puma_pot(w, q, 0, bad, false, false, sup);                   // unpowered
    exo::app::watch_puma_pot(w, q, SensorFrame::kNoPot, bad, false, true, sup);  // no reading
  }
  EXPECT_FALSE(sup.safe_stop());
  EXPECT_EQ(w.mismatches.n, 10u);
}

// The pots' ADC failing (a conversion that timed out) on kPumaPotReadings PUMA reads in a row is a
// driver error, powered or not; one good reading in between restarts the count.
TEST(PumaApp, PotAdcFailingOnThreeReadsInARowIsADriverError) {
  const Vec6 q = home();
  for (bool armed : {true, false}) {
    Supervisor sup;
    sup.init_done();
    exo::app::PumaPotWatch w;
    const auto none = SensorFrame::kNoPot;
    for (int k = 0; k < 10; ++k) {
      for (unsigned n = 1; n < exo::app::kPumaPotReadings; ++n) EXPECT_FALSE(exo::app::watch_puma_pot(w, q, none, 0.0, true, armed, sup));
      EXPECT_FALSE(exo::app::watch_puma_pot(w, q, 0, exo::rig::pot_volts(0, q[0]), false, armed, sup));
    }
    EXPECT_FALSE(sup.safe_stop());
    unsigned n = 0;
    while (!sup.safe_stop() && n < 10) {
      exo::app::watch_puma_pot(w, q, none, 0.0, true, armed, sup);
      ++n;
    }
    EXPECT_EQ(n, exo::app::kPumaPotReadings);
    EXPECT_EQ(sup.first_cause(), Fault::kDriverError);
  }
}
