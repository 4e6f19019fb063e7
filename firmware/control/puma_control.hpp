// PUMA 560 joint control: computed torque with a PD outer loop (dissertation eq. 3.2) on the
// generated abbreviated model (or the full RNE, for comparison), joint-PD-only mode, torque
// saturation and joint velocity limits. dt is an argument; no I/O.
#pragma once
#include <cstdint>

#include "firmware/control/puma_rne.hpp"
#include "firmware/core/clamp.hpp"
#include "firmware/core/fault.hpp"

namespace exo::control::puma {

// sin q_i and cos q_i (trig::sin_cos, firmware/core/trig.hpp): the abbreviated model's inputs.
struct JointTrig {
  double s[kDof], c[kDof];
};
JointTrig joint_trig(const Vec6& q);
class JointMemo;  // puma_kinematics.hpp: the period's terms of one q, shared

// Abbreviated tau = H qdd + C qd + G in double (the generated header, evaluated once per call).
// Each of q, or of its joint_trig(q) (the same numbers).
Vec6 abbrev_torque(const Vec6& q, const Vec6& qd, const Vec6& qdd);
Vec6 abbrev_gravity(const Vec6& q);
Mat6 abbrev_mass_matrix(const Vec6& q);
Vec6 abbrev_coriolis(const Vec6& q, const Vec6& qd);
Vec6 abbrev_torque(const JointTrig& t, const Vec6& qd, const Vec6& qdd);
Vec6 abbrev_gravity(const JointTrig& t);
Mat6 abbrev_mass_matrix(const JointTrig& t);
void abbrev_mass_matrix(const JointTrig& t, Mat6& m);  // the same into m (a memo's, with no copy)
Vec6 abbrev_coriolis(const JointTrig& t, const Vec6& qd);
// C(q, qd) qd is a quadratic form in qd: its coefficients, of q alone, evaluated once
// (abbrev_coriolis_terms), then summed for any qd; abbrev_coriolis(abbrev_coriolis_terms(t), qd)
// is abbrev_coriolis(t, qd), bit for bit (the generated coriolis() is the same two steps).
inline constexpr int kCoriolisTerms = 55;  // the generated model's (checked where it is included)
struct CoriolisTerms {
  alignas(16) double k[kCoriolisTerms];  // 16-byte aligned: the generated double sum loads its pairs
};
CoriolisTerms abbrev_coriolis_terms(const JointTrig& t);
void abbrev_coriolis_terms(const JointTrig& t, CoriolisTerms& k);  // the same into k (a memo's, with no copy)
Vec6 abbrev_coriolis(const CoriolisTerms& k, const Vec6& qd);
// tau = H qdd + C qd + G from H, C qd and G already evaluated (abbrev_mass_matrix,
// abbrev_coriolis, abbrev_gravity of one q): what abbrev_torque(q, qd, qdd) returns.
Vec6 abbrev_torque(const Mat6& H, const Vec6& cqd, const Vec6& g, const Vec6& qdd);
// The inverse of a symmetric positive definite M (the mass matrix) from its Cholesky factor L:
// M^-1 = L^-T L^-1, about 1/10 of the LU inverse's instructions (M.inverse(), whose triangular
// solves go through Eigen's blocked matrix kernels), equal to it within rounding. Only M's lower
// triangle is read. Not positive definite (a pivot not > 0, or not finite): M.inverse(). A joint 6
// coupled with no other (the abbreviated model's M) is inverted as the 5 x 5 block and 1 / M(5, 5).
Mat6 spd_inverse(const Mat6& m);
void spd_inverse(const Mat6& m, Mat6& inv);  // the same into inv (a memo's, with no copy; not m itself)
// The same model evaluated in q16_16 (inputs rounded to q16_16, sin/cos from its table).
Vec6 abbrev_torque_q16(const Vec6& q, const Vec6& qd, const Vec6& qdd);

// Friction feed-forward at joint speed qd: viscous + Coulomb, the Coulomb part scaled by
// clamp(qd / ramp, -1, 1) (puma::friction's model, smoothed through zero).
Vec6 friction_feedforward(const Vec6& qd, double ramp_radps);

// A joint reference: position, velocity, acceleration.
struct JointRef {
  Vec6 q = Vec6::Zero(), qd = Vec6::Zero(), qdd = Vec6::Zero();
};

enum class CtMode : std::uint8_t {
  kComputedTorqueAbbrev,  // eq. 3.2 with the generated abbreviated model
  kComputedTorqueFull,    // eq. 3.2 with the full RNE
  kJointPd,               // local joint PD only (Fig. 2-14 a), no model
  kJointPdGravity,        // local joint PD plus the abbreviated gravity term
};

struct CtConfig {
  CtMode mode = CtMode::kComputedTorqueAbbrev;
  // Outer loop of eq. 3.2 (per joint): e'' + Kv e' + Kp e = 0, here wn = 30 rad/s, critically
  // damped (wn T = 0.09 at the 3 ms control period).
  Vec6 kp_per_s2 = Vec6::Constant(900.0);
  Vec6 kv_per_s = Vec6::Constant(60.0);
  // Joint PD modes: torque gains. Defaults: the same 20 rad/s bandwidth on the diagonal inertia
  // of the stretched-out arm with rotor inertia (about 4, 7, 1.3, 0.2, 0.2, 0.2 kg m^2).
  Vec6 pd_kp_nm_per_rad = (Vec6() << 1600, 2800, 520, 80, 80, 80).finished();
  Vec6 pd_kd_nms_per_rad = (Vec6() << 160, 280, 52, 8, 8, 8).finished();
  Vec6 torque_max_nm = Eigen::Map<const Vec6>(kTorqueMax_nm.data());
  Vec6 velocity_max_radps = Eigen::Map<const Vec6>(kVelocityMax_radps.data());
  // The F~ of eq. 3.2: viscous + Coulomb friction (puma_params) fed forward on the reference
  // velocity, the Coulomb part ramped in over |qd_d| < coulomb_ramp (no chatter at rest).
  bool friction_compensation = true;
  double coulomb_ramp_radps = 0.05;
  // An actual joint speed above this factor times the limit is an overspeed fault.
  double overspeed_factor = 1.25;
};

struct CtOutput {
  Vec6 tau_nm = Vec6::Zero();
  bool saturated = false;       // some joint torque was clipped
  bool velocity_limited = false;  // the reference speed was clipped
  bool overspeed = false;       // the arm moves faster than overspeed_factor x the limit
};

class ComputedTorque {
 public:
  explicit ComputedTorque(const CtConfig& cfg = {}) : cfg_(cfg) {}
  const CtConfig& config() const { return cfg_; }
  void set_mode(CtMode m) { cfg_.mode = m; }

  // q, qd: measured joint state. Non-finite inputs give zero torque and overspeed = true. The
  // model's terms of q are taken from (and left in) a memo shared with q's other users.
  CtOutput update(const JointRef& ref, const Vec6& q, const Vec6& qd, JointMemo& memo);

  std::uint32_t saturation_count() const { return saturations_; }
  std::uint32_t velocity_limit_count() const { return velocity_limits_; }
  std::uint32_t overspeed_count() const { return overspeeds_; }

 private:
  CtConfig cfg_;
  Counter saturations_{}, velocity_limits_{}, overspeeds_{};
};

// Joint velocity from successive positions: backward difference through a first-order low-pass
// (cut-off fc). The first sample gives zero velocity.
class VelocityEstimator {
 public:
  explicit VelocityEstimator(double cutoff_hz = 50.0) : fc_hz_(cutoff_hz) {}
  void reset() { primed_ = false; }
  const Vec6& update(const Vec6& q, double dt_s);
  const Vec6& velocity() const { return qd_; }

 private:
  double fc_hz_;
  double gain_dt_s_ = 0.0, gain_ = 0.0;  // the filter's coefficient of the last dt (0: none yet)
  bool primed_ = false;
  Vec6 q_prev_ = Vec6::Zero(), qd_ = Vec6::Zero();
};

}  // namespace exo::control::puma
