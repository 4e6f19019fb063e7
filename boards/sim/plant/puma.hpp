// PUMA 560 rigid-body dynamics for the plant: Craig's recursive Newton-Euler on the
// dissertation's modified-DH parameters and Armstrong-Khatib-Burdick masses and inertias
// (see docs/sim.md), plus reflected rotor inertia, viscous and Coulomb friction (motor side,
// reflected through the gears), amplifier torque limits, brakes when arm power is off, and an
// external wrist force entering as J^T F.
// Forward dynamics: M(q) by the composite-rigid-body algorithm (4x cheaper than six RNE passes)
// and the bias from one RNE pass, both over one set of joint transforms per step, solved by
// Cholesky (the semi-implicit step may reuse the factor while the joints move little and
// extrapolate the bias between evaluations: PumaParams, on by default). Both are written for the PUMA's twists of exactly 0 and +-90 degrees (each joint's rotation a planar
// rotation and a signed permutation of the axes, the DH offsets compiled in).
// Tests hold both equal to firmware/control/puma_rne (the controller's model). The integrator is
// selectable: semi-implicit Euler for the board (cheap, good long-term energy behaviour) or
// classical RK4 (the energy test).
#pragma once
#include <array>
#include <cmath>
#include <cstdint>

#include "boards/sim/plant/pair.hpp"
#include "firmware/control/puma_params.hpp"
#include "firmware/rig/rig.hpp"

namespace exo::sim {

using Vec6 = std::array<double, 6>;
struct V3 {
  double x = 0, y = 0, z = 0;
};
// a == b element by element (std::array's ==: 0.0 equals -0.0, a NaN equals nothing) as a mask,
// two elements per compare (GCC's vector extension: SSE2's cmpeqpd on x86-64); all_lanes(m) for
// a == b, all_lanes(eq_lanes(a, b) & eq_lanes(c, d)) for both pairs. Each load is of 16 bytes:
// the arm's step stores its state in pairs, so the loads are forwarded from those stores.
using Lanes2 = I64x2;  // what a compare of two gives
[[gnu::always_inline]] inline Lanes2 eq_lanes(const Vec6& a, const Vec6& b) {
  const auto at = [](const Vec6& v, unsigned i) { return load_pair(v.data() + i); };
  return (at(a, 0) == at(b, 0)) & (at(a, 2) == at(b, 2)) & (at(a, 4) == at(b, 4));
}
[[gnu::always_inline]] inline bool all_lanes(Lanes2 m) { return (m[0] & m[1]) != 0; }

// The joint transforms of one configuration: cos and sin of each joint angle (the twists and the
// DH lengths are fixed: control::puma::kDh, compiled into the recursions).
struct PumaChain {
  double c[6], s[6];
};

// Rigid-body and motor parameters come from firmware/control/puma_params.hpp (one source for
// the plant and the controller's model); a scenario may override them per run.
// The geometry (twists, DH lengths) is control::puma::kDh, not a parameter: the recursions are
// written for its twists of 0 and +-90 degrees.
struct PumaParams {
  // The arm carries the exoskeleton: link 6 with the payload merged (puma_params.hpp).
  std::array<double, 6> mass_kg = control::puma::kLoadedArm.mass_kg;
  std::array<std::array<double, 3>, 6> com_m = control::puma::kLoadedArm.com_m;
  std::array<std::array<double, 3>, 6> inertia_kgm2 = control::puma::kLoadedArm.inertia_kgm2;
  std::array<double, 6> rotor_inertia_kgm2 = control::puma::kMotorInertia_kgm2;
  std::array<double, 6> gear_ratio = control::puma::kGearRatio;
  std::array<double, 6> viscous_motor_nms = control::puma::kMotorViscous;
  std::array<double, 6> coulomb_pos_motor_nm = control::puma::kMotorCoulombPos;
  std::array<double, 6> coulomb_neg_motor_nm = control::puma::kMotorCoulombNeg;
  double coulomb_smoothing_radps = 0.01;  // [A] joint speed below which Coulomb friction ramps linearly to 0
  // Amplifier torque limits [N m] (the peak torques of the PUMA amplifiers).
  std::array<double, 6> torque_limit_nm = control::puma::kTorqueMax_nm;
  // Mechanical stops: the rig's joint ranges (firmware/rig/rig.hpp).
  std::array<double, 6> q_min_rad = rig::kPumaJointMinRad;
  std::array<double, 6> q_max_rad = rig::kPumaJointMaxRad;
  double gravity_mps2 = control::puma::kGravity_mps2;
  bool friction = true;
  bool motor_inertia = true;
  // Two options of the semi-implicit step (step() only; forward_dynamics and bias_nm stay exact),
  // on by default: the factor of M + dt dF/dqd reused until a joint has moved mass_hold_rad from
  // where it was factored (or a friction slope or the step changes; 0: a fresh factor every
  // step), and the bias by RNE every bias_every steps, extrapolated linearly in between (1: every
  // step; 0 and 1 together are the exact step). docs/sim.md ("Integrators and steps") gives what
  // they move.
  double mass_hold_rad = 1e-3;
  unsigned bias_every = 3;
};

struct PumaState {
  // [A] the PUMA's working pose (the firmware tests' too, tests/support/puma_circle.hpp): the
  // classic ready pose (0, -90, 90, 0, 0, 0) deg is the arm stretched straight up with q5 = 0, a
  // shoulder, elbow and wrist singularity where the admittance latches kPumaLimit at once.
  // Every encoder count stays within +-2^15 (the TRC004 driver's signed start).
  Vec6 q_rad{0.0, -0.35, 0.5, 0.0, 0.75, 0.0};
  Vec6 qd_radps{};
};

enum class PumaIntegrator { kSemiImplicitEuler, kRk4 };

class Puma {
 public:
  PumaParams p{};
  PumaState s{};
  PumaIntegrator integrator = PumaIntegrator::kSemiImplicitEuler;

  // Craig's RNE over the cached joint transforms: C(q, qd) qd + G(q), without the rotors.
  // (The same recursion as firmware/control/puma_rne, specialised to share the transforms with
  // the mass matrix and the Jacobian; a test holds the two equal.)
  Vec6 bias_nm(const Vec6& q, const Vec6& qd) const;
  // Mass matrix (row-major 6x6), including reflected rotor inertia when p.motor_inertia.
  void mass_matrix(const Vec6& q, double M[36]) const;
  // Joint accelerations for the applied joint torques tau (friction is added inside). With
  // implicit_dt > 0 the friction is taken at qd + implicit_dt qdd (linearised: M + dt dF/dqd):
  // the semi-implicit step's friction, stable at the arm's 1 ms step where the Coulomb ramp's
  // slope alone would give dt dF/dqd / M ~ 1 on joint 1.
  Vec6 forward_dynamics(const Vec6& q, const Vec6& qd, const Vec6& tau, double implicit_dt = 0.0) const;
  Vec6 friction_nm(const Vec6& qd) const;
  Vec6 friction_slope(const Vec6& qd) const;  // dF/dqd per joint (the friction is per joint)

  // Frame-6 origin (the wrist centre, where the grip and F/T sensor are) in the base frame,
  // frame 6's rotation (row-major 3x3), the linear Jacobian (3x6, row-major) and, when Jw is
  // given, the angular one (3x6: the joint axes in the base frame). A point p fixed to link 6
  // moves with Jv + Jw x (p - pos), column by column.
  void wrist(const Vec6& q, V3& pos, double R[9], double Jv[18], double* Jw = nullptr) const;
  // Potential + kinetic energy [J] (the kinetic part includes the rotors).
  double energy_j(const Vec6& q, const Vec6& qd) const;

  // One step with the commanded joint torques (clamped to the limits) and an external force on
  // the wrist centre (base frame) held. brakes: joints locked (arm power off).
  void step(double dt, const Vec6& tau_cmd_nm, const V3& wrist_force_n, bool brakes);
  // The torque actually applied after the amplifier limits.
  Vec6 applied_torque_nm(const Vec6& tau_cmd_nm) const;

 private:
  // One-entry cache: the step evaluates the wrist and the dynamics at the same q.
  const PumaChain& chain_for(const Vec6& q) const;
  mutable PumaChain chain_{};
  mutable Vec6 chain_q_{};
  mutable bool chain_valid_ = false;
  // The semi-implicit step's qdd with the held factor and the extrapolated bias (p.mass_hold_rad,
  // p.bias_every).
  Vec6 step_accel(const Vec6& q, const Vec6& qd, const Vec6& tau, double dt);
  void stop_and_store(const Vec6& q, const Vec6& qd);
  struct HeldFactor {  // lower Cholesky factor of M + dt dF/dqd at q
    double L[36]{};
    double inv_diag[6]{};  // 1 / L's diagonal
    Vec6 q{}, slope{};
    double dt = 0.0;
    bool valid = false;
  };
  HeldFactor held_{};
  struct HeldBias {
    Vec6 h{}, h_prev{};       // the last two RNE evaluations, span steps apart (0: one only)
    Vec6 q_next{}, qd_next{};  // the state the last step left
    double dt = 0.0;
    unsigned age = 0, span = 0;  // steps since the last evaluation
    bool valid = false;
  };
  HeldBias bias_{};
};

}  // namespace exo::sim
