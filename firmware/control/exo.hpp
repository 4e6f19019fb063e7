// The ISU exoskeleton (dissertation sections 2.2.3 and 2.2.4): forward kinematics of the simplified
// planar model, gravity compensation (eq. 2.2-2.5) and the PSD tracking PD loop.
//
// Joint angles: theta1 proximal, theta2 distal (motor encoders); theta3 = 1.5 theta2 (gears).
// The link lengths a..m, the fixed angles phi1, phi2 and the link masses are not given in the
// dissertation: the rig module instantiates them (firmware/rig/exo_geometry.hpp, assumptions).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>

#include "firmware/control/filters.hpp"
#include "firmware/core/fixed_point.hpp"
#include "firmware/core/same_bits.hpp"
#include "firmware/core/trig.hpp"

namespace exo::control {

struct ExoGeometry {
  // Figure 2-6 / 2-9 link lengths [m].
  double a_m, b_m, c_m, d_m, e_m, f_m, g_m, h_m, j_m, k_m, l_m, m_m;
  double phi1_rad, phi2_rad;
  double link1_mass_kg, link2_mass_kg;
  // Eq. 2.4: "30 % of the mass of link 1 is located at P1, and 60 % of link 2 at P2".
  double p1_mass_fraction = 0.3;
  double p2_mass_fraction = 0.6;
  double gravity_mps2 = 9.81;
};

template <class T>
struct Vec2 {
  T x{};
  T y{};
};

template <class T>
struct ExoPoints {
  Vec2<T> p1;   // mass point of virtual link 1 (eq. 2.2)
  Vec2<T> p2;   // mass point of virtual link 2 (eq. 2.3)
  Vec2<T> tip;  // centre of the distal yoke (where the finger coil sits)
};

// An angle's cosine and sine, and the angle-sum identities.
template <class T>
struct CosSin {
  T c, s;
};
template <class T>
CosSin<T> angle_sum(const CosSin<T>& a, const CosSin<T>& b) {
  return {a.c * b.c - a.s * b.s, a.s * b.c + a.c * b.s};
}
template <class T>
CosSin<T> angle_difference(const CosSin<T>& a, const CosSin<T>& b) {
  return {a.c * b.c + a.s * b.s, a.s * b.c - a.c * b.s};
}

// Eq. 2.2-2.5 for one geometry, its constant trigonometry (phi1, phi2) evaluated once: the
// firmware keeps one for its per-tick evaluation; exo_forward and exo_gravity below build one per
// call. Trigonometry once per joint: sin/cos of theta1 and of theta2 / 2 (theta2 = 2 (theta2 / 2),
// theta3 = 1.5 theta2 = theta2 + theta2 / 2); every sum of angles by the identities above
// (rounding aside, the same as each sum's own sin/cos).
template <class T>
class ExoModel {
 public:
  explicit ExoModel(const ExoGeometry& g)
      : g_(g),
        phi1_{T(std::cos(g.phi1_rad)), T(std::sin(g.phi1_rad))},
        phi2_{T(std::cos(g.phi2_rad)), T(std::sin(g.phi2_rad))},
        lcp_(T(g.l_m * std::cos(g.phi1_rad))),
        bc_(T(g.b_m - g.c_m)),
        fg_(T(g.f_m - g.g_m)),
        kl_(T(g.k_m - g.l_m)),
        base_y_(T(g.a_m - g.d_m)),
        m1_(T(g.p1_mass_fraction * g.link1_mass_kg)),
        m2_(T(g.p2_mass_fraction * g.link2_mass_kg)),
        m12_(m1_ + m2_),
        gr_(T(g.gravity_mps2)) {}

  // The one joint's trigonometry the model takes: (cos x, sin x) of x = theta1 and of x = theta2 / 2
  // (half_of(theta2): the same product the model forms).
  // A double's by trig::sin_cos (firmware/core/trig.hpp), q16_16's by its table.
  static CosSin<T> cos_sin(T x) {
    if constexpr (std::is_same_v<T, double>) {
      const trig::SinCos t = trig::sin_cos(x);
      return {t.cos, t.sin};
    } else {
      using scalar::cos;
      using scalar::sin;
      return {cos(x), sin(x)};
    }
  }
  // Two at once (trig::sin_cos2 for a double: each the bits of cos_sin).
  static void cos_sin2(T x0, T x1, CosSin<T>& a0, CosSin<T>& a1) {
    if constexpr (std::is_same_v<T, double>) {
      trig::SinCos t0, t1;
      trig::sin_cos2(x0, x1, t0, t1);
      a0 = {t0.cos, t0.sin};
      a1 = {t1.cos, t1.sin};
    } else {
      a0 = cos_sin(x0);
      a1 = cos_sin(x1);
    }
  }
  static T half_of(T th2) { return T(0.5) * th2; }

  // Forward kinematics. P1 and P2 follow eq. 2.2-2.3 as printed. The yoke centre is taken at the
  // end of the three driven links b, f, k (angles theta1, theta1 + theta2, theta1 + 1.5 theta2)
  // above the base offset a - d [assumption: Figure 2-6(a) is not reproduced in the text].
  ExoPoints<T> forward(T th1, T th2) const {
    CosSin<T> a1, ah;
    cos_sin2(th1, half_of(th2), a1, ah);
    const Angles a = angles(a1, ah);
    const ExoGeometry& g = g_;
    ExoPoints<T> p = mass_points(a);
    p.tip.x = T(g.b_m) * a.a1.c + T(g.f_m) * a.a12.c + T(g.k_m) * a.a13.c;
    p.tip.y = T(g.a_m - g.d_m) + T(g.b_m) * a.a1.s + T(g.f_m) * a.a12.s + T(g.k_m) * a.a13.s;
    return p;
  }

  // Gravity compensation torques [N m], eq. 2.4-2.5, with the virtual link lengths d1 = |P1|
  // (eq. 2.2) and d2 = |P2 - P1| (eq. 2.3; the printed second term repeats the x difference, the
  // y difference is meant). m1, m2: the link masses at P1, P2.
  std::array<T, 2> gravity(T th1, T th2) const {
    CosSin<T> a1, ah;
    cos_sin2(th1, half_of(th2), a1, ah);
    return gravity(a1, ah);
  }
  // The same from the joints' trigonometry: a1 = cos_sin(theta1), ah = cos_sin(half_of(theta2)).
  std::array<T, 2> gravity(const CosSin<T>& a1, const CosSin<T>& ah) const {
    using scalar::sqrt;
    const Angles a = angles(a1, ah);
    const ExoPoints<T> p = mass_points(a);
    const T d1 = sqrt(p.p1.x * p.p1.x + p.p1.y * p.p1.y);
    const T dx = p.p2.x - p.p1.x;
    const T dy = p.p2.y - p.p1.y;
    const T d2 = sqrt(dx * dx + dy * dy);
    const T g2 = d2 * m2_ * a.a12.c * gr_;
    const T g1 = d1 * m12_ * a.a1.c * gr_ + g2;
    return {g1, g2};
  }

 private:
  // Every angle eq. 2.2-2.3 and the yoke take, from theta1's and theta2 / 2's.
  struct Angles {
    CosSin<T> a1, a12, a13, a1p, a12p2, a12p, a13p;
  };
  Angles angles(const CosSin<T>& a1, const CosSin<T>& ah) const {
    const CosSin<T> a2{T(1.0) - T(2.0) * ah.s * ah.s, T(2.0) * ah.s * ah.c};
    const CosSin<T> a12 = angle_sum(a1, a2);
    const CosSin<T> a13 = angle_sum(a1, angle_sum(a2, ah));
    return {a1, a12, a13, angle_difference(a1, phi1_), angle_sum(a12, phi2_), angle_difference(a12, phi1_),
            angle_difference(a13, phi1_)};
  }
  // P1 and P2 (eq. 2.2-2.3); the tip left at zero.
  ExoPoints<T> mass_points(const Angles& a) const {
    const ExoGeometry& g = g_;
    const T c1 = a.a1.c, s1 = a.a1.s;
    const T c12 = a.a12.c, s12 = a.a12.s;
    const T c13 = a.a13.c, s13 = a.a13.s;
    const T c1p = a.a1p.c, s1p = a.a1p.s;
    const T c12p2 = a.a12p2.c, s12p2 = a.a12p2.s;
    const T c12p = a.a12p.c, s12p = a.a12p.s;
    const T c13p = a.a13p.c, s13p = a.a13p.s;
    const T base_y = base_y_;
    const T lcp = lcp_;
    ExoPoints<T> p;
    p.p1.x = bc_ * c1 + T(g.e_m) * c1p;
    p.p1.y = base_y + bc_ * s1 + T(g.e_m) * s1p;
    p.p2.x = T(g.b_m) * c1 + fg_ * c12 + T(g.h_m) * s1p + T(g.j_m) * c12p2 + kl_ * c13 + T(g.m_m) * s12p + lcp * c13p;
    p.p2.y = base_y + T(g.b_m) * s1 + fg_ * s12 - T(g.h_m) * c1p + T(g.j_m) * s12p2 + kl_ * s13 - T(g.m_m) * c12p +
             lcp * s13p;
    return p;
  }

  ExoGeometry g_;
  CosSin<T> phi1_, phi2_;
  T lcp_;  // l cos phi1
  // The geometry's differences and masses eq. 2.2-2.5 take, formed once (the same operations on
  // the same values as in each evaluation): b - c, f - g, k - l, a - d; m1, m2 (eq. 2.4's
  // fractions of the link masses), m1 + m2; g.
  T bc_, fg_, kl_, base_y_, m1_, m2_, m12_, gr_;
};

// Eq. 2.4-2.5 at the measured joints, kept between ticks: evaluated again only when a joint's bits
// changed (the encoders count whole steps: a tick that reads the same counts has the same angles),
// and each joint's trigonometry only when that joint's own bits did (the distal joint reads the
// same count on most ticks the proximal one moves). The same bits as model.gravity(theta1, theta2)
// for every call (same_bits: a pure function of equal bits).
class ExoGravityMemo {
 public:
  const std::array<double, 2>& at(const ExoModel<double>& model, const std::array<double, 2>& theta_rad) {
    const bool th1_same = valid_ && same_bits(theta_rad[0], at_rad_[0]);
    const bool th2_same = valid_ && same_bits(theta_rad[1], at_rad_[1]);
    if (th1_same && th2_same) return nm_;
    if (!th1_same && !th2_same) {
      ExoModel<double>::cos_sin2(theta_rad[0], ExoModel<double>::half_of(theta_rad[1]), a1_, ah_);
    } else if (!th1_same) {
      a1_ = ExoModel<double>::cos_sin(theta_rad[0]);
    } else {
      ah_ = ExoModel<double>::cos_sin(ExoModel<double>::half_of(theta_rad[1]));
    }
    nm_ = model.gravity(a1_, ah_);
    at_rad_ = theta_rad;
    valid_ = true;
    return nm_;
  }
  // The last evaluation's torques [N m] (zero before the first), and (cos, sin) of its theta1.
  const std::array<double, 2>& nm() const { return nm_; }
  const CosSin<double>& theta1_trig() const { return a1_; }

 private:
  std::array<double, 2> at_rad_{}, nm_{};
  CosSin<double> a1_{}, ah_{};
  bool valid_ = false;
};

template <class T>
ExoPoints<T> exo_forward(const ExoGeometry& g, T th1, T th2) {
  return ExoModel<T>(g).forward(th1, th2);
}
template <class T>
std::array<T, 2> exo_gravity(const ExoGeometry& g, T th1, T th2) {
  return ExoModel<T>(g).gravity(th1, th2);
}

// PSD tracking (section 2.2.4, Fig. 2-11): a PD loop on the coil-to-yoke misalignment. P acts
// on the PSD error itself; its rate is the finite difference through the 5 Hz Tustin low-pass
// (the dissertation filters the differentiated signal, whose noise the difference amplifies);
// the motor's own velocity (finite difference of the joint encoder) adds damping; gravity
// compensation and known disturbances are fed forward. Torques are clamped as a vector
// (direction preserved).
struct ExoTrackingParams {
  std::array<double, 2> kp_nm_per_m{400.0, 200.0};   // torque per metre of PSD error [assumption]
  std::array<double, 2> kd_nms_per_m{1.5, 1.0};      // torque per m/s of filtered error rate
  std::array<double, 2> kv_nms_per_rad{0.02, 0.02};  // motor damping on the joint rate
  double filter_hz = 5.0;                            // [D 2.2.4]
  double dt_s = 1e-3;
  std::array<double, 2> torque_limit_nm{2.0, 2.0};   // the board's limit (rig.hpp)
  bool gravity_compensation = true;
};

template <class T>
class ExoTracker {
 public:
  void configure(const ExoTrackingParams& p) {
    p_ = p;
    for (int i = 0; i < 2; ++i) {
      err_rate_[i].configure(p.filter_hz, p.dt_s);
      joint_rate_[i].configure(0.0, p.dt_s);  // plain finite difference [D 2.2.4]
      kp_[i] = T(p.kp_nm_per_m[i]);
      kd_[i] = T(p.kd_nms_per_m[i]);
      kv_[i] = T(p.kv_nms_per_rad[i]);
    }
  }
  void reset(const std::array<T, 2>& psd_err_m, const std::array<T, 2>& theta_rad) {
    for (int i = 0; i < 2; ++i) {
      err_rate_[i].reset(psd_err_m[i]);
      joint_rate_[i].reset(theta_rad[i]);
    }
  }
  // One tick: PSD errors [m] and joint angles [rad] in, joint torques [N m] out. feedforward_nm:
  // known disturbances to cancel, e.g. the coil force's reaction on the yoke (F r): without it
  // the yoke is pushed off the coil exactly when the finger presses hardest. dt_s: the interval
  // since the previous tick as measured (the rates' differences); 0: the configured period.
  std::array<T, 2> update(const ExoGeometry& g, const std::array<T, 2>& psd_err_m, const std::array<T, 2>& theta_rad,
                          const std::array<T, 2>& feedforward_nm = {}, double dt_s = 0.0) {
    const std::array<T, 2> grav = p_.gravity_compensation ? exo_gravity(g, theta_rad[0], theta_rad[1])
                                                           : std::array<T, 2>{};
    return update_given_gravity(grav, psd_err_m, theta_rad, feedforward_nm, dt_s);
  }
  // The same with eq. 2.4-2.5 at theta_rad evaluated by the caller (exo_gravity(g, theta_rad[0],
  // theta_rad[1]), which the firmware's supervisor shares); ignored without gravity_compensation.
  std::array<T, 2> update_given_gravity(const std::array<T, 2>& gravity_nm, const std::array<T, 2>& psd_err_m,
                                        const std::array<T, 2>& theta_rad, const std::array<T, 2>& feedforward_nm = {},
                                        double dt_s = 0.0) {
    return update_given_gravity(gravity_nm, psd_err_m, theta_rad, feedforward_nm, SampleInterval::of(dt_s));
  }
  // The same with the interval and its reciprocal formed by the caller (SampleInterval).
  std::array<T, 2> update_given_gravity(const std::array<T, 2>& gravity_nm, const std::array<T, 2>& psd_err_m,
                                        const std::array<T, 2>& theta_rad, const std::array<T, 2>& feedforward_nm,
                                        const SampleInterval& dt) {
    std::array<T, 2> tau{};
    const std::array<T, 2> grav = p_.gravity_compensation ? gravity_nm : std::array<T, 2>{};
    for (int i = 0; i < 2; ++i) {
      const T e = psd_err_m[i];
      const T de = err_rate_[i].update(psd_err_m[i], dt);
      const T w = joint_rate_[i].update(theta_rad[i], dt);
      tau[i] = kp_[i] * e + kd_[i] * de - kv_[i] * w + grav[i] + feedforward_nm[i];
    }
    return clamp_vector(tau);
  }
  // Scales the torque vector so that no component exceeds its limit (direction preserved).
  std::array<T, 2> clamp_vector(std::array<T, 2> tau) const {
    double scale = 1.0;
    for (int i = 0; i < 2; ++i) {
      const double m = scalar::to_double(scalar::abs(tau[i]));
      const double lim = p_.torque_limit_nm[i];
      if (m > lim && m > 0.0) scale = std::min(scale, lim / m);
    }
    if (scale < 1.0) {
      for (auto& t : tau) t = t * T(scale);
    }
    return tau;
  }

 private:
  ExoTrackingParams p_{};
  std::array<FilteredDifferentiator<T>, 2> err_rate_{};
  std::array<FilteredDifferentiator<T>, 2> joint_rate_{};
  std::array<T, 2> kp_{}, kd_{}, kv_{};
};

// Finger position along the rendered (vertical) axis, eq. 5.1:
// y_finger = y_puma + y_exoskeleton + e_PSD.
template <class T>
T finger_position(T y_puma_m, T y_exo_m, T e_psd_m) {
  return y_puma_m + y_exo_m + e_psd_m;
}

}  // namespace exo::control
