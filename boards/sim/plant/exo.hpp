// The exoskeleton's 2-DOF linkage (dissertation section 2.2.3): theta1 proximal, theta2 distal,
// theta3 = 1.5 theta2 through gears, each joint driven by a geared DC motor through the LM12
// power stage, with the gravity terms of eq. 2.4-2.5 computed from the variable-length virtual
// links d1, d2 (eq. 2.2-2.3). Joint inertia is taken as diagonal (the links are light and the
// reflected rotor inertia dominates) [A].
#pragma once
#include <array>

#include "firmware/control/exo.hpp"
#include "firmware/rig/exo_geometry.hpp"
#include "firmware/rig/rig.hpp"

namespace exo::sim {

// The linkage geometry, link masses and the gravity model are the control side's
// (firmware/control/exo.hpp with firmware/rig/exo_geometry.hpp): one geometry for the plant
// and the firmware. Eq. 2.4-2.5 are a lumped model; the plant takes them as the true gravity.
using control::ExoGeometry;

// Motor and stage values follow the rig's assumed drive (firmware/rig/rig.hpp) so the
// firmware's torque-per-volt scale is what the plant does at stall.
struct ExoParams {
  ExoGeometry geom = rig::kExoGeometry;
  std::array<double, 2> link_inertia_kgm2{4e-4, 1.5e-4}; // [A] about each joint
  std::array<double, 2> gear_ratio = rig::kExoGearRatio;
  std::array<double, 2> rotor_inertia_kgm2{1.2e-6, 1.2e-6};  // [A] small coreless DC motor
  std::array<double, 2> torque_const_nm_per_a{0.023, 0.023};  // rig.hpp; back-EMF constant equal in SI
  std::array<double, 2> winding_ohm{2.0, 2.0};                // rig.hpp
  std::array<double, 2> amp_gain_v_per_v{2.0, 2.0};           // rig.hpp: 324 + LM12 stage
  std::array<double, 2> current_limit_a{5.0, 5.0};            // [A] LM12 current limit
  std::array<double, 2> viscous_nms{2e-3, 1e-3};              // [A] joint-side
  std::array<double, 2> theta_min_rad = rig::kExoJointMinRad;  // hard stops at the rig's range
  std::array<double, 2> theta_max_rad = rig::kExoJointMaxRad;
};

struct ExoState {
  std::array<double, 2> theta_rad = rig::kExoHomeRad;  // 60 deg, 0
  std::array<double, 2> omega_radps{};
  std::array<double, 2> motor_current_a{};
};

class Exo {
 public:
  ExoParams p{};
  ExoState s{};

  double joint_inertia(unsigned i) const {
    return p.link_inertia_kgm2[i] + p.gear_ratio[i] * p.gear_ratio[i] * p.rotor_inertia_kgm2[i];
  }
  // Motor shaft angle [rad] of joint i (what the encoder sees).
  double motor_angle_rad(unsigned i) const { return s.theta_rad[i] * p.gear_ratio[i]; }

  // One semi-implicit Euler step with the amplifier input volts and external joint torques held.
  void step(double dt, const std::array<double, 2>& dac_v, const std::array<double, 2>& ext_torque_nm) {
    step(dt, dac_v, ext_torque_nm, gravity_nm());
  }
  // The same with the gravity torques given (the plant evaluates them once per arm step).
  void step(double dt, const std::array<double, 2>& dac_v, const std::array<double, 2>& ext_torque_nm,
            const std::array<double, 2>& gravity_nm);
  // Eq. 2.4-2.5 at the current angles.
  std::array<double, 2> gravity_nm() const;

 private:
  // The control side's model of p.geom (its constant trigonometry evaluated once), rebuilt when
  // p.geom is not the geometry it was built from: the same numbers as exo_gravity(p.geom, ...).
  mutable control::ExoModel<double> model_{p.geom};
  mutable ExoGeometry model_geom_ = p.geom;
};

// Inline: the plant calls it every step (10 kHz).
inline void Exo::step(double dt, const std::array<double, 2>& dac_v, const std::array<double, 2>& ext_torque_nm,
                      const std::array<double, 2>& grav) {
  for (unsigned i = 0; i < 2; ++i) {
    // Voltage-driven winding (its inductance is far faster than the mechanics): the back-EMF
    // is what makes the unpowered motor a damper.
    const double motor_w = s.omega_radps[i] * p.gear_ratio[i];
    double cur = (p.amp_gain_v_per_v[i] * dac_v[i] - p.torque_const_nm_per_a[i] * motor_w) / p.winding_ohm[i];
    if (cur > p.current_limit_a[i]) cur = p.current_limit_a[i];
    if (cur < -p.current_limit_a[i]) cur = -p.current_limit_a[i];
    s.motor_current_a[i] = cur;
    const double tau = p.gear_ratio[i] * p.torque_const_nm_per_a[i] * cur - p.viscous_nms[i] * s.omega_radps[i] -
                       grav[i] + ext_torque_nm[i];
    s.omega_radps[i] += dt * tau / joint_inertia(i);
    s.theta_rad[i] += dt * s.omega_radps[i];
    if (s.theta_rad[i] > p.theta_max_rad[i]) {
      s.theta_rad[i] = p.theta_max_rad[i];
      if (s.omega_radps[i] > 0) s.omega_radps[i] = 0;
    } else if (s.theta_rad[i] < p.theta_min_rad[i]) {
      s.theta_rad[i] = p.theta_min_rad[i];
      if (s.omega_radps[i] < 0) s.omega_radps[i] = 0;
    }
  }
}

}  // namespace exo::sim
