// The exoskeleton's 2-DOF linkage (dissertation section 2.2.3): theta1 proximal, theta2 distal,
// theta3 = 1.5 theta2 through gears, each joint driven by a geared DC motor through the LM12
// power stage, with the gravity terms of eq. 2.4-2.5 computed from the variable-length virtual
// links d1, d2 (eq. 2.2-2.3). Joint inertia is taken as diagonal (the links are light and the
// reflected rotor inertia dominates) [A].
#pragma once
#include <array>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "boards/sim/plant/pair.hpp"
#include "firmware/control/exo.hpp"
#include "firmware/rig/exo_geometry.hpp"
#include "firmware/rig/rig.hpp"

namespace exo::sim {

// The linkage geometry, link masses and the gravity model are the control side's
// (firmware/control/exo.hpp with firmware/rig/exo_geometry.hpp): one geometry for the plant
// and the firmware. Eq. 2.4-2.5 are a lumped model; the plant takes them as the true gravity.
using control::ExoGeometry;

// Motor and stage values follow the rig's assumed drive (firmware/rig/rig.hpp) so the
// firmware's torque-per-volt scale is what the plant does at stall. Each joint pair here and in
// ExoState is 16-byte aligned: Exo::advance loads them as aligned pairs (exo_detail::lda).
struct ExoParams {
  ExoGeometry geom = rig::kExoGeometry;
  alignas(16) std::array<double, 2> link_inertia_kgm2{4e-4, 1.5e-4}; // [A] about each joint
  alignas(16) std::array<double, 2> gear_ratio = rig::kExoGearRatio;
  alignas(16) std::array<double, 2> rotor_inertia_kgm2{1.2e-6, 1.2e-6};  // [A] small coreless DC motor
  alignas(16) std::array<double, 2> torque_const_nm_per_a{0.023, 0.023};  // rig.hpp; back-EMF constant equal in SI
  alignas(16) std::array<double, 2> winding_ohm{2.0, 2.0};                // rig.hpp
  alignas(16) std::array<double, 2> amp_gain_v_per_v{2.0, 2.0};           // rig.hpp: 324 + LM12 stage
  alignas(16) std::array<double, 2> current_limit_a{5.0, 5.0};            // [A] LM12 current limit
  alignas(16) std::array<double, 2> viscous_nms{2e-3, 1e-3};              // [A] joint-side
  alignas(16) std::array<double, 2> theta_min_rad = rig::kExoJointMinRad;  // hard stops at the rig's range
  alignas(16) std::array<double, 2> theta_max_rad = rig::kExoJointMaxRad;
};

struct ExoState {
  alignas(16) std::array<double, 2> theta_rad = rig::kExoHomeRad;  // 60 deg, 0
  alignas(16) std::array<double, 2> omega_radps{};
  alignas(16) std::array<double, 2> motor_current_a{};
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
            const std::array<double, 2>& gravity_nm) {
    prepare(dac_v);
    advance(dt, ext_torque_nm, gravity_nm);
  }
  // That step in two parts, for a caller that steps many times with p and the amplifier inputs
  // unchanged: prepare once (what of the step depends on them alone), then advance each step.
  void prepare(const std::array<double, 2>& dac_v);
  void advance(double dt, const std::array<double, 2>& ext_torque_nm, const std::array<double, 2>& gravity_nm);
  // Eq. 2.4-2.5 at the current angles.
  std::array<double, 2> gravity_nm() const;

 private:
  // prepare's: amp dac, gear kt, -limit, 1/R and 1/J (J the joint inertia, joint_inertia) per
  // joint: advance multiplies by the reciprocals (a division in each step's dependency chain
  // held it up).
  alignas(16) std::array<double, 2> drive_v_{};
  alignas(16) std::array<double, 2> gear_kt_{};
  alignas(16) std::array<double, 2> neg_limit_a_{};
  alignas(16) std::array<double, 2> inv_winding_per_ohm_{};
  alignas(16) std::array<double, 2> inv_inertia_per_kgm2_{};
  // The control side's model of p.geom (its constant trigonometry evaluated once), rebuilt when
  // p.geom is not the geometry it was built from: the same numbers as exo_gravity(p.geom, ...).
  mutable control::ExoModel<double> model_{p.geom};
  mutable ExoGeometry model_geom_ = p.geom;
};

// Inline: the plant calls them every step (10 kHz). Both joints at once, lane i joint i (GCC's
// vector extension, SSE2 on x86-64): per lane the same operations in the same order as
//   motor_w = omega gear;  cur = (amp dac - kt motor_w) (1/R), clamped to +-limit;
//   tau = gear kt cur - viscous omega - gravity + external;  omega += dt tau (1/J);
//   theta += dt omega, at a hard stop theta held there and omega toward it zeroed.
namespace exo_detail {
inline D2 ld(const std::array<double, 2>& a) { return load_pair(a.data()); }
// ld of one of the pairs declared alignas(16) (ExoParams', ExoState's, Exo's own): an aligned
// load, which SSE2 takes as an operand of the arithmetic (an unaligned load is an instruction of
// its own). The caller's arrays (dac_v, ext, grav) are not aligned: ld.
inline D2 lda(const std::array<double, 2>& a) { return *reinterpret_cast<const D2*>(a.data()); }
inline void st(std::array<double, 2>& a, D2 v) { store_pair(a.data(), v); }
// Whether a lane of x is above hi or below lo (SSE2: the two compares' sign masks; GCC's generic
// lane test of an OR of masks renormalises each lane first, eight instructions more).
inline bool beyond(D2 x, D2 hi, D2 lo) {
#if defined(__SSE2__)
  return (_mm_movemask_pd(_mm_cmpgt_pd(x, hi)) | _mm_movemask_pd(_mm_cmplt_pd(x, lo))) != 0;
#else
  const auto out = (x > hi) | (x < lo);
  return (out[0] | out[1]) != 0;
#endif
}
}  // namespace exo_detail

inline void Exo::prepare(const std::array<double, 2>& dac_v) {
  using namespace exo_detail;
  const D2 gear = ld(p.gear_ratio);
  st(drive_v_, ld(p.amp_gain_v_per_v) * ld(dac_v));
  st(gear_kt_, gear * ld(p.torque_const_nm_per_a));
  st(neg_limit_a_, -ld(p.current_limit_a));
  const D2 one = {1.0, 1.0};
  st(inv_winding_per_ohm_, one / ld(p.winding_ohm));
  st(inv_inertia_per_kgm2_, one / (ld(p.link_inertia_kgm2) + gear * gear * ld(p.rotor_inertia_kgm2)));  // 1/joint_inertia(i)
}

inline void Exo::advance(double dt, const std::array<double, 2>& ext_torque_nm, const std::array<double, 2>& grav) {
  using namespace exo_detail;
  const D2 gear = lda(p.gear_ratio), kt = lda(p.torque_const_nm_per_a), lim = lda(p.current_limit_a);
  const D2 neg_lim = lda(neg_limit_a_);
  D2 omega = lda(s.omega_radps);
  // Voltage-driven winding (its inductance is far faster than the mechanics): the back-EMF
  // is what makes the unpowered motor a damper.
  const D2 motor_w = omega * gear;
  D2 cur = (lda(drive_v_) - kt * motor_w) * lda(inv_winding_per_ohm_);
  cur = cur > lim ? lim : cur;
  cur = cur < neg_lim ? neg_lim : cur;
  st(s.motor_current_a, cur);
  // The external torques element by element: the caller's array is often a temporary just
  // written as two 8-byte stores, which one 16-byte load could not take from the store buffer.
  const D2 ext = {ext_torque_nm[0], ext_torque_nm[1]};
  const D2 tau = lda(gear_kt_) * cur - lda(p.viscous_nms) * omega - ld(grav) + ext;
  const D2 dt2 = {dt, dt};
  omega += dt2 * tau * lda(inv_inertia_per_kgm2_);
  D2 theta = lda(s.theta_rad) + dt2 * omega;
  const D2 zero = {0.0, 0.0};
  const D2 max = lda(p.theta_max_rad), min = lda(p.theta_min_rad);
  if (beyond(theta, max, min)) [[unlikely]] {  // else theta, omega kept
    const auto hi = theta > max;
    const auto lo = ~hi & (theta < min);
    theta = hi ? max : (lo ? min : theta);
    omega = (hi & (omega > zero)) | (lo & (omega < zero)) ? zero : omega;
  }
  st(s.theta_rad, theta);
  st(s.omega_radps, omega);
}

}  // namespace exo::sim
