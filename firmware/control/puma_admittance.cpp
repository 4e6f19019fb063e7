#include "firmware/control/puma_admittance.hpp"

#include <cmath>

#include "firmware/control/all_finite.hpp"
#include "firmware/control/puma_mat3.hpp"

namespace exo::control::puma {

Wrench FtConditioner::grip_weight_sensor(const Mat3& R0s) const {
  // Gravity on the grip, expressed in the sensor frame: R_s0 (0, 0, -m g).
  Wrench w;
  w.force_n = R0s.transpose() * Vec3(0.0, 0.0, -cfg_.grip_mass_kg * kGravity_mps2);
  w.torque_nm = cfg_.grip_com_m.cross(w.force_n);
  return w;
}

bool FtConditioner::capture_bias(const std::array<double, 6>& ft, const Mat3& R06) {
  const Vec6 raw = Eigen::Map<const Vec6>(ft.data());
  if (!all_finite(raw) || !all_finite(R06)) {
    faults_.inc();
    return false;
  }
  const Wrench g = grip_weight_sensor(R06 * cfg_.R_6s);
  bias_.head<3>() = raw.head<3>() - g.force_n;
  bias_.tail<3>() = raw.tail<3>() - g.torque_nm;
  return true;
}

bool FtConditioner::hand_wrench_base(const std::array<double, 6>& ft, const Mat3& R06, Wrench& out) {
  const Vec6 raw = Eigen::Map<const Vec6>(ft.data());
  if (!all_finite(raw) || !all_finite(R06) || raw.head<3>().norm() > cfg_.force_max_n) {
    faults_.inc();
    return false;
  }
  const Mat3 R0s = mat3::mul(R06, cfg_.R_6s);
  const Wrench g = grip_weight_sensor(R0s);
  Vec3 f = raw.head<3>() - bias_.head<3>() - g.force_n;
  Vec3 t = raw.tail<3>() - bias_.tail<3>() - g.torque_nm;
  // Dead-band on the magnitude: below it no force, above it the force unchanged (so a held
  // weight reads its full m g, not m g minus the band).
  if (f.norm() < cfg_.deadband_force_n) f.setZero();
  if (t.norm() < cfg_.deadband_torque_nm) t.setZero();
  out.force_n = mat3::mul(R0s, f);  // R0s f, inline
  out.torque_nm = mat3::mul(R0s, t);
  return true;
}

void Admittance::engage(const Vec3& x0_m, const Vec3& v0_mps) {
  x0_ = x0_m;
  tgt_ = CartesianTarget{};
  tgt_.x = x0_m;
  free_x_ = x0_m;
  free_v_ = Vec3::Zero();
  if (all_finite(v0_mps)) free_v_ = v0_mps.cwiseMax(-cfg_.velocity_max_mps).cwiseMin(cfg_.velocity_max_mps);
  tgt_.v = cfg_.mode == AdmittanceMode::kAcceleration ? free_v_ : Vec3::Zero();
  tgt_.R = R_;
  tgt_.w = R_ * w_body_;
  force_held_.setZero();
  wall_force_prev_.setZero();
  divider_phase_ = 0;
}

void Admittance::engage_rotation(const Mat3& R0) {
  R_ = all_finite(R0) ? R0 : Mat3::Identity();
  w_body_.setZero();
  tgt_.R = R_;
  tgt_.w.setZero();
  tgt_.alpha.setZero();
}

Vec3 euler_rigid_body_step(const Vec3& w, const Vec3& I, const Vec3& N, double b, double dt) {
  const auto f = [&](const Vec3& x) -> Vec3 { return (N - b * x - x.cross(I.cwiseProduct(x))).cwiseQuotient(I); };
  const Vec3 k1 = f(w), k2 = f(w + 0.5 * dt * k1), k3 = f(w + 0.5 * dt * k2), k4 = f(w + dt * k3);
  return w + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// eq. 3.5 in the body's axes; the orientation advances by the rotation vector w dt (Rodrigues)
// with the new w (semi-implicit, like the translation).
void Admittance::rotate(const Vec3& torque_base_nm, double dt_s) {
  const Vec3 N = R_.transpose() * torque_base_nm;
  const Vec3 w_old = w_body_;
  Vec3 w = euler_rigid_body_step(w_body_, cfg_.inertia_kgm2, N, cfg_.angular_damping_nm_s_per_rad, dt_s);
  const double wn = w.norm(), wmax = cfg_.angular_velocity_max_radps;
  if (wn > wmax) w *= wmax / wn;
  if (!all_finite(w)) w.setZero();
  const Vec3 th = w * dt_s;
  const double ang = th.norm();
  if (ang > 0.0) R_ = R_ * Eigen::AngleAxisd(ang, th / ang).toRotationMatrix();
  // Re-orthonormalise: the product of many rotations drifts.
  const Eigen::Quaterniond qn(R_);
  R_ = qn.normalized().toRotationMatrix();
  w_body_ = w;
  tgt_.R = R_;
  tgt_.w = R_ * w;
  tgt_.alpha = R_ * ((w - w_old) / dt_s);
}

// Perfectly plastic collision with every wall the point is past (skipping the spring-damper
// walls when moving the virtual object itself): back onto the wall, no velocity or acceleration
// into it. Returns whether the point touches any of them.
bool Admittance::apply_walls(Vec3& x, Vec3& v, Vec3& a, bool skip_reaction_walls) {
  bool contact = false;
  for (int k = 0; k < cfg_.wall_count && k < static_cast<int>(cfg_.walls.size()); ++k) {
    const Wall& w = cfg_.walls[static_cast<unsigned>(k)];
    if (skip_reaction_walls && w.reaction) continue;
    const double pen = w.normal.dot(x - x0_) - w.offset_m;
    if (pen < 0.0) continue;
    contact = true;
    x -= pen * w.normal;
    const double vn = w.normal.dot(v);
    if (vn > 0.0) v -= vn * w.normal;
    const double an = w.normal.dot(a);
    if (an > 0.0) a -= an * w.normal;
  }
  return contact;
}

const CartesianTarget& Admittance::update(const Vec3& force_in, const Vec3& x_actual_m, double dt_s,
                                          const Vec3& torque_nm) {
  if (!(dt_s > 0.0) || !all_finite(force_in) || !all_finite(x_actual_m)) return tgt_;
  if (cfg_.rotation && cfg_.mode == AdmittanceMode::kAcceleration) {
    if (all_finite(torque_nm)) rotate(torque_nm, dt_s);
  } else {
    w_body_.setZero();  // orientation held
    tgt_.w.setZero();
    tgt_.alpha.setZero();
  }
  const Vec3 g(0.0, 0.0, cfg_.gravity_z_mps2);
  Vec3 x, v, a;
  bool contact = false;
  switch (cfg_.mode) {
    case AdmittanceMode::kAcceleration: {
      // eq. 3.6-3.8 on the virtual object, with the walls' reaction of the previous step.
      a = (force_in + wall_force_prev_ - cfg_.mass_damping_n_s_per_m.cwiseProduct(free_v_)).cwiseQuotient(cfg_.mass_kg) + g;
      free_v_ += a * dt_s;
      for (int i = 0; i < 3; ++i) {
        const double vmax = cfg_.velocity_max_mps[i];
        if (std::fabs(free_v_[i]) > vmax) {
          free_v_[i] = std::copysign(vmax, free_v_[i]);
          if (a[i] * free_v_[i] > 0.0) a[i] = 0.0;
        }
      }
      free_x_ += free_v_ * dt_s;
      contact = apply_walls(free_x_, free_v_, a, true);
      // Spring-damper walls: the reaction on the object, from how far it sank in.
      wall_force_prev_.setZero();
      for (int k = 0; k < cfg_.wall_count && k < static_cast<int>(cfg_.walls.size()); ++k) {
        const Wall& w = cfg_.walls[static_cast<unsigned>(k)];
        const double pen = w.normal.dot(free_x_ - x0_) - w.offset_m;
        if (!w.reaction || pen < 0.0) continue;
        const double vin = std::fmax(0.0, w.normal.dot(free_v_));
        wall_force_prev_ -= (w.k_n_per_m * pen + w.b_n_s_per_m * vin) * w.normal;
      }
      x = free_x_;
      v = free_v_;
      break;
    }
    case AdmittanceMode::kVelocity: {
      a.setZero();
      v = force_in.cwiseQuotient(cfg_.damping_n_s_per_m);
      v = v.cwiseMax(-cfg_.velocity_max_mps).cwiseMin(cfg_.velocity_max_mps);
      x = tgt_.x + v * dt_s;
      break;
    }
    case AdmittanceMode::kPosition:
    case AdmittanceMode::kPositionDualLoop:
    default: {
      const int div = cfg_.mode == AdmittanceMode::kPositionDualLoop && cfg_.force_divider > 1 ? cfg_.force_divider : 1;
      if (divider_phase_ == 0) force_held_ = force_in;
      divider_phase_ = (divider_phase_ + 1) % div;
      a.setZero();
      v.setZero();
      // eq. 3.11 relative to the measured position; the step per update is bounded by the
      // velocity limit so a force spike cannot throw the target across the workspace.
      Vec3 dx = force_held_.cwiseQuotient(cfg_.stiffness_n_per_m);
      const Vec3 dmax = cfg_.velocity_max_mps * dt_s * static_cast<double>(div);
      dx = dx.cwiseMax(-dmax).cwiseMin(dmax);
      x = x_actual_m + dx;
      break;
    }
  }
  // The robot's target never crosses any wall.
  contact = apply_walls(x, v, a, false) || contact;
  tgt_.x = x;
  tgt_.v = v;
  tgt_.a = a;
  tgt_.in_contact = contact || wall_force_prev_.squaredNorm() > 0.0;
  tgt_.wall_force_n = wall_force_prev_;
  return tgt_;
}

KinFault cartesian_to_joint_ref(const CartesianTarget& tgt, const Mat3& R, const Vec6& q_ref, JointRef& out,
                                const JointLimits& lim) {
  Pose pose;
  pose.R = R;
  pose.p = tgt.x;
  JointRef r;
  JointTrig t;  // the solution's cos and sin from the solve: no second evaluation for J
  KinFault f = inverse_nearest(pose, q_ref, r.q, t, lim);
  if (f != KinFault::kNone) return f;
  Vec6 twist, acc;  // [v; w] and [a; alpha] by halves (a comma initializer was a call each)
  twist.head<3>() = tgt.v;
  twist.tail<3>() = tgt.w;
  acc.head<3>() = tgt.a;
  acc.tail<3>() = tgt.alpha;
  f = cartesian_to_joint_rates(r.q, t, twist, acc, r.qd, r.qdd);
  if (f != KinFault::kNone) return f;
  out = r;
  return KinFault::kNone;
}

}  // namespace exo::control::puma
