// PUMA 560 kinematics (Craig's modified DH, tool = frame 6 = the wrist centre): forward
// kinematics, the geometric Jacobian, the analytic inverse kinematics of the spherical wrist (all
// eight solutions, pick the nearest), and Cartesian velocity/acceleration to joint space. Near a
// singularity the mappings return a fault and leave their outputs untouched: never a NaN.
#pragma once
#include <array>
#include <cstdint>

#include "firmware/control/puma_control.hpp"
#include "firmware/control/puma_rne.hpp"
#include "firmware/core/same_bits.hpp"

namespace exo::control::puma {

enum class KinFault : std::uint8_t {
  kNone = 0,
  kUnreachable,  // target outside the workspace
  kJointLimit,   // no solution inside the joint limits
  kSingular,     // too close to a shoulder, elbow or wrist singularity
  kBadInput,     // a non-finite input
};
const char* to_string(KinFault f);

struct Pose {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();
};

// Frames 1..6 in the base: R0[i], p0[i] for i = 0..5 (frame i+1).
struct Frames {
  std::array<Mat3, kDof> R;
  std::array<Vec3, kDof> p;
};
Frames forward_frames(const Vec6& q);
Pose forward(const Vec6& q);
// What the users of the measured joints in one PUMA period share (the estimator's flange, the
// tool watch, the loop, the computed torque, the response and residual watches), each term
// evaluated once per distinct q when first asked for: joint_trig(q), forward_frames(q) (its link
// transforms from joint_trig(q): the same trig::sin_cos), forward(q), abbrev_mass_matrix(q) and
// its spd_inverse, abbrev_gravity(q), abbrev_coriolis_terms(q's trig). Two entries: the q asked
// for last and the one before (the residual watch's previous reading). Keyed on q's bits, so each
// returns what its function returns for every input.
class JointMemo {
  struct Entry {
    Vec6 q = Vec6::Zero();
    bool valid = false, have_trig = false, have_frames = false, have_mass = false, have_mass_inverse = false,
         have_gravity = false, have_coriolis = false;
    JointTrig trig{};
    Frames frames{};
    Pose pose{};
    Mat6 mass = Mat6::Zero();
    Mat6 mass_inverse = Mat6::Zero();
    Vec6 gravity = Vec6::Zero();
    CoriolisTerms coriolis{};
    bool holds(const Vec6& x) const { return valid && same_bits(x.data(), q.data(), kDof); }
    void rekey(const Vec6& x);
    // The terms of q.
    const JointTrig& trig_now();
    const Frames& frames_now();
    const Mat6& mass_matrix_now();
    const Mat6& mass_inverse_now();
    const Vec6& gravity_now();
    const CoriolisTerms& coriolis_terms_now();
  };

 public:
  // The terms of one q, keyed once (a user that asks for several of q's terms compares q's bits
  // once, not at every term): valid until two other q have been asked for.
  class Terms {
   public:
    const JointTrig& trig() { return e_.trig_now(); }
    const Frames& frames() { return e_.frames_now(); }
    const Pose& pose() {
      e_.frames_now();
      return e_.pose;
    }
    const Mat6& mass_matrix() { return e_.mass_matrix_now(); }
    const Mat6& mass_inverse() { return e_.mass_inverse_now(); }
    const Vec6& gravity() { return e_.gravity_now(); }
    const CoriolisTerms& coriolis_terms() { return e_.coriolis_terms_now(); }

   private:
    friend class JointMemo;
    explicit Terms(Entry& e) : e_(e) {}
    Entry& e_;
  };
  // q's terms; q becomes the last asked for (a new q takes the other entry's place).
  Terms at(const Vec6& q) {
    if (!entry_[last_].holds(q)) last_ = other(q);
    return Terms(entry_[last_]);
  }
  // q's terms beside those of the last asked-for q, which stays the last: a new q takes the other
  // entry's place (the residual watch's previous reading, after the period's q).
  Terms also(const Vec6& q) { return Terms(entry_[last_].holds(q) ? entry_[last_] : entry_[other(q)]); }
  const JointTrig& trig(const Vec6& q) { return at(q).trig(); }
  const Frames& frames(const Vec6& q) { return at(q).frames(); }
  const Pose& pose(const Vec6& q) { return at(q).pose(); }
  const Mat6& mass_matrix(const Vec6& q) { return at(q).mass_matrix(); }
  const Mat6& mass_inverse(const Vec6& q) { return at(q).mass_inverse(); }  // spd_inverse(mass_matrix(q))
  const Vec6& gravity(const Vec6& q) { return at(q).gravity(); }
  const CoriolisTerms& coriolis_terms(const Vec6& q) { return at(q).coriolis_terms(); }

 private:
  // The index of the entry other than the last asked-for, keyed on q (kept if it holds q).
  unsigned other(const Vec6& q) {
    const unsigned o = last_ ^ 1u;
    if (!entry_[o].holds(q)) entry_[o].rekey(q);
    return o;
  }
  Entry entry_[2];
  unsigned last_ = 0;
};

// Geometric Jacobian of frame 6 in the base: [v; w] = J qd.
Mat6 jacobian(const Vec6& q);
Mat6 jacobian(const Frames& f);  // of frames already computed (forward_frames(q)): the same numbers
// Jdot qd: the tool's [linear; angular] acceleration at qdd = 0, in the base.
Vec6 jacobian_dot_qd(const Vec6& q, const Vec6& qd);

// Singularity margins used by the Cartesian-to-joint mappings: the arm's 3x3 block (m/rad) and
// the wrist's (|sin q5|). Below them a mapping faults.
inline constexpr double kArmSigmaMin_m = 0.02;
inline constexpr double kWristSinMin = 0.05;

struct IkSolutions {
  std::array<Vec6, 8> q{};
  std::array<bool, 8> valid{};
  int count = 0;
};
// All analytic solutions (shoulder left/right x elbow up/down x wrist flip), not yet checked
// against joint limits. Angles in (-pi, pi].
IkSolutions inverse_all(const Pose& target);

// The solution closest (max-norm of the angle change, wrapping q1..q6 by 2 pi where the limits
// allow) to q_ref that lies inside the joint limits. At the wrist singularity q4 keeps q_ref's.
// trig_out: cos and sin of its angles as the solve has them (q1-q3's from their trig::sin_cos,
// q4-q6 from R03^T R06's entries over their norms; joint_trig(q_out) at the wrist
// singularity), which equal joint_trig(q_out) to rounding: for the rate solver.
KinFault inverse_nearest(const Pose& target, const Vec6& q_ref, Vec6& q_out, JointTrig& trig_out,
                         const JointLimits& lim);

// qd = J^-1 [v; w]; qdd = J^-1 ([a; alpha] - Jdot qd).
KinFault cartesian_to_joint_velocity(const Vec6& q, const Vec6& twist, Vec6& qd);
KinFault cartesian_to_joint_acceleration(const Vec6& q, const Vec6& qd, const Vec6& accel, Vec6& qdd);
// Both at once from t, q's cos and sin (joint_trig(q), or inverse_nearest's to rounding): J in
// closed form (the arm as a planar two-link arm turned by q1, the wrist's axes in frame 3), solved
// by its blocks; the results of the two calls above to rounding, and the same singular verdict.
KinFault cartesian_to_joint_rates(const Vec6& q, const JointTrig& t, const Vec6& twist, const Vec6& accel, Vec6& qd,
                                  Vec6& qdd);

// Margins of the configuration: arm block's smallest singular value [m] and |sin q5|.
struct SingularityMargins {
  double arm_sigma_min_m;
  double wrist_sin;
};
SingularityMargins singularity_margins(const Vec6& q);

bool within_limits(const Vec6& q, const JointLimits& lim = {});

}  // namespace exo::control::puma
