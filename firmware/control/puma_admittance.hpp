// PUMA admittance modes driven by the wrist F/T sensor (dissertation section 3.2): the hand's
// force sets a Cartesian target for the tool (frame 6 origin), which inverse kinematics turns
// into the joint reference for computed torque. Orientation is held at the engage pose.
//
//  - desired acceleration (eq. 3.4-3.8): virtual mass M, optional gravity (weight lifting),
//    virtual walls with perfectly plastic collision and an optional spring-damper reaction,
//    a per-axis Cartesian velocity limit (z 0.5 m/s in the dissertation);
//  - desired velocity (eq. 3.9): xd = B^-1 F, a = 0;
//  - desired position (eq. 3.11): x_d = x + K^-1 F, v = a = 0, optionally with the force loop
//    at 1/force_divider of the position loop's rate (the dual-loop variant, Fig. 3-18).
//
// Conventions: the F/T reading is the wrench the grip applies to the sensor (hand force plus the
// grip's weight plus the sensor's bias) in the sensor frame, which is frame 6 rotated by R_6s.
// Cartesian positions are in the base frame; walls are planes through offsets measured from
// the engage position.
#pragma once
#include <array>
#include <cstdint>

#include "firmware/control/puma_kinematics.hpp"
#include "firmware/control/puma_control.hpp"
#include "firmware/core/fault.hpp"

namespace exo::control::puma {

struct FtConfig {
  Mat3 R_6s = Mat3::Identity();  // sensor axes in frame 6
  double grip_mass_kg = 0.0;     // what hangs beyond the sensor
  Vec3 grip_com_m = Vec3::Zero();  // its centre of mass, sensor frame
  double deadband_force_n = 1.0;   // |F| below this reads as no force
  double deadband_torque_nm = 0.1;
  double force_max_n = 600.0;      // a reading beyond this is a sensor fault
};

struct Wrench {
  Vec3 force_n = Vec3::Zero();
  Vec3 torque_nm = Vec3::Zero();
};

// Bias removal, grip weight compensation, dead-band, rotation to the base frame.
class FtConditioner {
 public:
  explicit FtConditioner(const FtConfig& cfg = {}) : cfg_(cfg) {}
  // Takes the current reading as zero hand force (grip weight predicted at R06).
  bool capture_bias(const std::array<double, 6>& ft, const Mat3& R06);
  // The hand's wrench on the grip in the base frame. False (out untouched) for a non-finite or
  // out-of-range reading; counted.
  bool hand_wrench_base(const std::array<double, 6>& ft, const Mat3& R06, Wrench& out);
  std::uint32_t fault_count() const { return faults_; }
  const FtConfig& config() const { return cfg_; }

 private:
  Wrench grip_weight_sensor(const Mat3& R0s) const;  // R0s = R06 R_6s
  FtConfig cfg_;
  Vec6 bias_ = Vec6::Zero();
  Counter faults_{};
};

enum class AdmittanceMode : std::uint8_t { kAcceleration, kVelocity, kPosition, kPositionDualLoop };

struct Wall {
  Vec3 normal = Vec3::UnitY();  // unit; the allowed side is normal . (x - x0) <= offset
  double offset_m = 0.1;
  // false: perfectly plastic, the object stops at the wall. true: also a spring-damper reaction
  // force on the virtual object (it sinks in by F/k, felt as a gradual build-up; the robot's
  // target stays on the wall).
  bool reaction = false;
  double k_n_per_m = 375.0;
  double b_n_s_per_m = 0.0;
};

struct AdmittanceConfig {
  AdmittanceMode mode = AdmittanceMode::kAcceleration;
  Vec3 mass_kg = Vec3::Constant(5.0);
  // The virtual mass's weight as an acceleration along base z: -kGravity_mps2 for weight lifting
  // (Fig. 3-12), 0 for a mass in zero gravity.
  double gravity_z_mps2 = 0.0;
  Vec3 mass_damping_n_s_per_m = Vec3::Zero();      // B of eq. 3.4 in the acceleration mode
  Vec3 damping_n_s_per_m = Vec3::Constant(100.0);  // velocity mode
  Vec3 stiffness_n_per_m = Vec3::Constant(1e5);    // position mode (1000 N/cm)
  Vec3 velocity_max_mps{1.0, 1.0, 0.5};
  std::array<Wall, 4> walls{};
  int wall_count = 0;
  int force_divider = 3;  // dual-loop: force sampled every 3rd position update
  // Rotational admittance (eq. 3.5, acceleration mode only): the hand's torque turns a virtual
  // rigid body, I w' + w x I w = N - B_r w in its own axes (the tool's at engage), I principal.
  // Off: the orientation is held at the engage pose.
  bool rotation = false;
  Vec3 inertia_kgm2 = Vec3::Constant(0.05);  // [A] a hand-held tool-sized body
  double angular_damping_nm_s_per_rad = 0.0;
  double angular_velocity_max_radps = 1.0;   // [A] the norm of w
};

struct CartesianTarget {
  Vec3 x = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero();
  // Orientation and angular velocity / acceleration (base frame): the rotational admittance's
  // body; without it R stays the engage orientation and w = alpha = 0.
  Mat3 R = Mat3::Identity();
  Vec3 w = Vec3::Zero(), alpha = Vec3::Zero();
  Vec3 wall_force_n = Vec3::Zero();  // the spring-damper reaction, for display
  bool in_contact = false;
};

class Admittance {
 public:
  explicit Admittance(const AdmittanceConfig& cfg = {}) : cfg_(cfg) {}
  // Starts at x0 (walls measured from it) with the virtual object moving at v0 (a scene swapped
  // in mid-motion keeps the object's velocity, within the new speed limit).
  void engage(const Vec3& x0_m, const Vec3& v0_mps = Vec3::Zero());
  // The rotational body starts at orientation R0 (base frame), at rest.
  void engage_rotation(const Mat3& R0);
  // F: the hand's force (base frame); x_actual: the tool's measured position (position mode);
  // N: the hand's torque (base frame), used by the rotational admittance.
  const CartesianTarget& update(const Vec3& force_n, const Vec3& x_actual_m, double dt_s,
                                const Vec3& torque_nm = Vec3::Zero());
  const CartesianTarget& target() const { return tgt_; }
  const AdmittanceConfig& config() const { return cfg_; }
  AdmittanceConfig& config() { return cfg_; }

 private:
  bool apply_walls(Vec3& x, Vec3& v, Vec3& a, bool skip_reaction_walls);
  void rotate(const Vec3& torque_base_nm, double dt_s);
  AdmittanceConfig cfg_;
  CartesianTarget tgt_{};
  // Acceleration mode: the virtual object's own state. With a spring-damper wall it may sink
  // into the wall (the reaction pushes it back); the robot's target is its projection.
  Vec3 free_x_ = Vec3::Zero(), free_v_ = Vec3::Zero();
  Vec3 x0_ = Vec3::Zero();
  Vec3 force_held_ = Vec3::Zero();
  Vec3 wall_force_prev_ = Vec3::Zero();
  int divider_phase_ = 0;
  Mat3 R_ = Mat3::Identity();  // the rotational body: orientation (base frame) ...
  Vec3 w_body_ = Vec3::Zero();  // ... and angular velocity in its own axes
};

// Euler's equations of a rigid body with principal inertia I (body axes): w' = I^-1 (N - B w -
// w x I w), one classical RK4 step of dt with N held. Shared by the admittance and its test.
Vec3 euler_rigid_body_step(const Vec3& w_body, const Vec3& inertia, const Vec3& torque_body, double damping,
                           double dt_s);

// Cartesian target (position, velocity, acceleration of the tool; orientation R with the target's
// angular velocity and acceleration, zero unless rotating) to the joint reference, nearest to q_ref.
KinFault cartesian_to_joint_ref(const CartesianTarget& tgt, const Mat3& R, const Vec6& q_ref, JointRef& out,
                                const JointLimits& lim = {});

}  // namespace exo::control::puma
