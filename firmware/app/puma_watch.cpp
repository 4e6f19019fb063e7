// The PUMA response detector (fault 15, firmware/app/puma.hpp): a joint's velocity change between
// two readings against what the abbreviated dynamics allow at the rig's torque limits. And the
// torque residual (also fault 15, firmware/app/puma.hpp): a generalized-momentum observer on the
// same model.
#include <cmath>

#include "firmware/app/puma.hpp"
#include "firmware/control/all_finite.hpp"
#include "firmware/control/puma_control.hpp"
#include "firmware/control/puma_kinematics.hpp"
#include "firmware/control/puma_mat3.hpp"
#include "firmware/core/clamp.hpp"
#include "firmware/rig/rig.hpp"

namespace exo::app {

namespace cp = control::puma;

bool watch_puma_response(PumaResponseWatch& w, const cp::Vec6& q, std::uint64_t read_ns, bool armed, Supervisor& sup,
                         cp::JointMemo& memo) {
  if (sup.clear_count() != w.clears_seen) {
    w.clears_seen = sup.clear_count();
    w.readings = 0;
  }
  if (!armed || !control::all_finite(q) || read_ns == 0 || (w.readings > 0 && read_ns <= w.ns1)) {
    w.readings = 0;
    return false;
  }
  bool jump = false;
  if (w.readings >= 2) {
    const double dt1 = static_cast<double>(read_ns - w.ns1) * 1e-9, dt0 = static_cast<double>(w.ns1 - w.ns2) * 1e-9;
    const cp::Vec6 dv = (q - w.q1) / dt1 - (w.q1 - w.q2) / dt0;
    cp::JointMemo::Terms terms = memo.at(q);
    const cp::Vec6 tau = Eigen::Map<const cp::Vec6>(rig::kPumaTorqueLimitNm.data()) + terms.gravity().cwiseAbs();
    const cp::Vec6 qdd_max = 2.0 * (terms.mass_inverse().cwiseAbs() * tau);
    for (unsigned j = 0; j < 6; ++j) {
      const double quant = kPumaResponseCounts * std::fabs(rig::kPumaRadPerCount[j]) * (1.0 / dt1 + 1.0 / dt0);
      const double ratio = std::fabs(dv[j]) / (qdd_max[j] * 0.5 * (dt1 + dt0) + quant);
      if (ratio > w.max_ratio) w.max_ratio = ratio;
      if (ratio > 1.0) jump = true;
    }
  }
  w.q2 = w.q1;
  w.ns2 = w.ns1;
  w.q1 = q;
  w.ns1 = read_ns;
  if (w.readings < 2) ++w.readings;
  if (!jump) return false;
  w.jumps.inc();
  w.readings = 0;  // the jump is reported once; the watch restarts from the new reading
  sup.report(Fault::kPumaResponse);
  return true;
}

bool watch_puma_residual(PumaResidualWatch& w, const cp::Vec6& q, std::uint64_t read_ns, const cp::Vec6& tau_written,
                         const std::array<double, 6>& ft, bool ft_valid, const cp::Mat3& R_6s, bool armed,
                         Supervisor& sup, cp::JointMemo& memo) {
  if (sup.clear_count() != w.clears_seen) {
    w.clears_seen = sup.clear_count();
    w.readings = 0;
  }
  // Without a valid F/T reading the hand's wrench is unknown (a pull beyond the sensor's range reads
  // as saturated): nothing to compare with, the observer restarts.
  if (!armed || !ft_valid || !control::all_finite(q) || !control::all_finite(tau_written) || read_ns == 0 ||
      (w.readings > 0 && read_ns <= w.ns1)) {
    w.readings = 0;
    return false;
  }
  cp::JointMemo::Terms terms = memo.at(q);  // q's terms (keyed once)
  // The hand's wrench at this reading, as joint torques.
  cp::Vec6 ext = cp::Vec6::Zero();
  const cp::Vec6 f = Eigen::Map<const cp::Vec6>(ft.data());
  if (control::all_finite(f)) {  // valid readings are finite; a non-finite one counts as no hand
    const cp::Frames& fr = terms.frames();  // one evaluation for R06 and the axes (and the loop's pose)
    const cp::Mat3 R0s = cp::mat3::mul(fr.R[5], R_6s);
    const cp::Vec3 f0 = cp::mat3::mul(R0s, cp::Vec3(f.head<3>())), m0 = cp::mat3::mul(R0s, cp::Vec3(f.tail<3>()));
    // J^T [f0; m0]: column i of J is [z_i x (p6 - p_i); z_i].
    for (unsigned i = 0; i < 6; ++i)
      ext[i] = fr.R[i].col(2).dot(m0 + (fr.p[5] - fr.p[i]).cross(f0));
  }
  cp::Vec6 tau = tau_written;  // what the rig I/O writes: clamped to the rig's limits
  for (unsigned j = 0; j < 6; ++j)
    tau[j] = clamp_between(-rig::kPumaTorqueLimitNm[j], rig::kPumaTorqueLimitNm[j], tau[j]);
  bool trip = false;
  if (w.readings >= 1) {
    const std::uint64_t dt_b_ns = read_ns - w.ns1;
    const double dt_b = static_cast<double>(dt_b_ns) * 1e-9;
    const cp::Vec6 v_b = (q - w.q1) / dt_b;
    // M at the interval's midpoint as the mean of M at its two readings (O(dq^2) off M of the
    // midpoint's q): q's from the period's memo (the computed torque's), q1's from the memo's
    // other entry (the last period's q; evaluated again, to the same bits, if it is not that).
    cp::JointMemo::Terms last = memo.also(w.q1);
    // 2 M_b into the slot that is not 2 M_a's (kept there for the next period: no copy).
    const unsigned a_slot = w.m2_a_slot, b_slot = a_slot ^ 1u;
    cp::Mat6& m2_b = w.m2[b_slot];
    m2_b = terms.mass_matrix() + last.mass_matrix();
    if (w.readings >= 2) {
      // Between the midpoints of the last interval (a) and this one (b), around reading q1.
      const double dt_a = static_cast<double>(w.dt_a_ns) * 1e-9, dt = 0.5 * (dt_a + dt_b);
      const cp::Vec6 v = 0.5 * (w.v_a + v_b);
      const cp::Vec6 tau_bar = (0.5 * dt_a * w.tau_a + 0.5 * dt_b * tau) / dt;
      // [p_b - p_a - (M_b - M_a) v] / dt = (M_a + M_b) (v_b - v_a) / (2 dt).
      const cp::Vec6 e = (w.m2[a_slot] + m2_b) * (v_b - w.v_a) * (0.25 / dt) + cp::abbrev_coriolis(last.coriolis_terms(), v) + last.gravity() +
                         cp::friction_feedforward(v, kPumaResidualFrictionRampRadS) - tau_bar - w.ext1;
      if (w.readings >= 3) {
        if (dt != w.gain_dt_s) {  // the PUMA period is nearly always the same: its coefficient kept
          w.gain = 1.0 - std::exp(-kPumaResidualGainPerS * dt);
          w.gain_dt_s = dt;
        }
        w.r += w.gain * (e - w.r);
      } else {
        w.r = cp::Vec6::Zero();
        w.readings = 3;
      }
      for (unsigned j = 0; j < 6; ++j) {
        const double a = std::fabs(w.r[j]);
        if (a > w.peak_nm[j]) w.peak_nm[j] = a;
        if (a > kPumaResidualNm[j]) trip = true;
      }
    } else {
      w.readings = 2;
    }
    w.v_a = v_b;
    w.m2_a_slot = b_slot;
    w.dt_a_ns = dt_b_ns;
  } else {
    w.readings = 1;
  }
  w.tau_a = tau;
  w.q1 = q;
  w.ns1 = read_ns;
  w.ext1 = ext;
  if (!trip) return false;
  w.trips.inc();
  w.readings = 0;  // reported once; the observer restarts from the next readings
  sup.report(Fault::kPumaResponse /* the torque residual */);
  return true;
}

bool watch_puma_pot(PumaPotWatch& w, const cp::Vec6& q, std::uint8_t pot_joint, double pot_v, bool pot_failed,
                    bool armed, Supervisor& sup) {
  if (sup.clear_count() != w.clears_seen) {
    w.clears_seen = sup.clear_count();
    w.failed = 0;
    w.over = {};
  }
  if (!armed) w.over = {};  // the pot failures still count: a failing ADC is a fault unpowered too
  // The pot itself: its ADC failing is a driver error (the reading is already counted).
  w.failed = pot_failed ? static_cast<std::uint8_t>(w.failed + 1) : 0;
  if (w.failed >= kPumaPotReadings) {
    w.failed = 0;
    sup.report(Fault::kDriverError /* the pots' ADC */);
    return true;
  }
  if (!armed || pot_joint >= 6 || !std::isfinite(pot_v) || !control::all_finite(q)) return false;
  const unsigned j = pot_joint;
  const double d = std::fabs(pot_v - rig::pot_volts(j, q[j]));
  if (d > w.peak_v[j]) w.peak_v[j] = d;
  if (!(d > kPumaPotToleranceV)) {
    w.over[j] = 0;
    return false;
  }
  w.mismatches.inc();
  if (++w.over[j] < kPumaPotReadings) return false;
  w.over = {};  // reported once; the streaks restart
  w.trips.inc();
  sup.report(Fault::kPumaResponse /* encoder against pot */);
  return true;
}

}  // namespace exo::app
