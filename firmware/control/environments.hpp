// The virtual environments (dissertation chapter 5 and section 3.2.1) as small value types.
// Each takes the finger position x [m] and velocity v [m/s] along the rendered axis (and dt where
// it has dynamics) and returns the force on the finger [N] along that axis. Parameters are the
// scene's (scene.hpp), converted to the scalar T once at construction.
#pragma once
#include <array>

#include "firmware/control/scene.hpp"
#include "firmware/core/fixed_point.hpp"

namespace exo::control {

template <class T>
T side_sign(Side s) {
  return s == Side::kAbove ? T(-1.0) : T(1.0);
}

// Stiff wall (section 5.2.1): penetration p = s (pos - x), f = K p + B dp/dt for p > 0, never
// pulling (f >= 0): the unilateral wall of Fig. 5-6(b).
template <class T>
class Wall {
 public:
  Wall() = default;
  explicit Wall(const WallParams& p) : pos_(T(p.pos_m)), s_(side_sign<T>(p.side)), k_(T(p.k_npm)), b_(T(p.b_nspm)) {}
  T force(T x, T v) const {
    const T pen = s_ * (pos_ - x);
    if (!(T(0.0) < pen)) return T(0.0);
    const T f = k_ * pen - b_ * s_ * v;
    return f < T(0.0) ? T(0.0) : s_ * f;
  }
  T surface() const { return pos_; }

 private:
  T pos_{}, s_{T(1.0)}, k_{}, b_{};
};

// Push-button (section 5.2.2, Fig. 5-7): see ButtonParams for the profile. Hysteresis: the click
// (reaching x3) switches to the release profile until the finger is back above x2.
template <class T>
class Button {
 public:
  Button() = default;
  explicit Button(const ButtonParams& p)
      : pos_(T(p.pos_m)),
        s_(side_sign<T>(p.side)),
        f_init_(T(p.f_init_n)),
        f_detent_(T(p.f_detent_n)),
        f_drop_(T(p.f_drop_n)),
        x2_(T(p.x2_m)),
        x3_(T(p.x3_m)),
        x4_(T(p.x4_m)),
        k_(T(p.k_stiff_npm)),
        b_(T(p.b_nspm)),
        ramp_(T((p.f_detent_n - p.f_init_n) / p.x2_m)) {}

  // The static profile at depth d (no damping), for the current click state.
  T profile(T d) const {
    if (!(T(0.0) < d)) return T(0.0);
    if (d < x2_) return clicked_ ? f_drop_ : f_init_ + ramp_ * d;  // clicked only holds for d >= x2
    if (d < x3_) return clicked_ ? f_drop_ : f_detent_;
    if (d < x4_) return f_drop_;
    return f_drop_ + k_ * (d - x4_);
  }
  T force(T x, T v) {
    const T d = s_ * (pos_ - x);
    if (!(d < x3_) && !clicked_) {
      clicked_ = true;
      ++clicks_;
    }
    if (d < x2_) clicked_ = false;  // back on the ramp: the next push clicks again
    if (!(T(0.0) < d)) return T(0.0);
    T f = profile(d) - b_ * s_ * v;
    if (f < T(0.0)) f = T(0.0);
    return s_ * f;
  }
  bool clicked() const { return clicked_; }
  unsigned clicks() const { return clicks_; }
  T surface() const { return pos_; }

 private:
  T pos_{}, s_{T(1.0)}, f_init_{}, f_detent_{}, f_drop_{}, x2_{}, x3_{}, x4_{}, k_{}, b_{}, ramp_{};
  bool clicked_ = false;
  unsigned clicks_ = 0;
};

// Yo-yo (section 5.2.3, eq. 5.3): M xv'' + B xv' + K xv = B xf' + K xf (+ M g), integrated by
// RK4 over each tick with the finger's position and velocity held (zero-order hold). The finger
// feels the reaction of the coupling, -(K (xf - r - xv) + B (xf' - xv')).
template <class T>
class Yoyo {
 public:
  Yoyo() = default;
  Yoyo(const YoyoParams& p, double dt_s)
      : inv_m_(T(1.0 / p.mass_kg)),
        k_(T(p.k_npm)),
        b_(T(p.b_nspm)),
        r_(T(p.rest_offset_m)),
        g_(T(p.gravity_mps2)),
        dt_(dt_s),
        half_dt_(dt_s / 2),
        sixth_dt_(dt_s / 6) {}

  // Places the yo-yo at rest under the finger (including the static sag under gravity).
  void reset(T xf) {
    xv_ = xf - r_ + (k_ == T(0.0) ? T(0.0) : g_ / (k_ * inv_m_));
    vv_ = T(0.0);
  }
  void set_state(T xv, T vv) {
    xv_ = xv;
    vv_ = vv;
  }
  // One tick; returns the force on the finger after it.
  T step(T xf, T vf) {
    using scalar::mul;
    const T a1 = accel(xf, vf, xv_, vv_);
    const T x2 = xv_ + mul(vv_, half_dt_), v2 = vv_ + mul(a1, half_dt_);
    const T a2 = accel(xf, vf, x2, v2);
    const T x3 = xv_ + mul(v2, half_dt_), v3 = vv_ + mul(a2, half_dt_);
    const T a3 = accel(xf, vf, x3, v3);
    const T x4 = xv_ + mul(v3, dt_), v4 = vv_ + mul(a3, dt_);
    const T a4 = accel(xf, vf, x4, v4);
    xv_ = xv_ + mul(vv_ + T(2.0) * v2 + T(2.0) * v3 + v4, sixth_dt_);
    vv_ = vv_ + mul(a1 + T(2.0) * a2 + T(2.0) * a3 + a4, sixth_dt_);
    return finger_force(xf, vf);
  }
  T finger_force(T xf, T vf) const { return -(k_ * (xf - r_ - xv_) + b_ * (vf - vv_)); }
  T position() const { return xv_; }
  T velocity() const { return vv_; }

 private:
  T accel(T xf, T vf, T x, T v) const { return (k_ * (xf - r_ - x) + b_ * (vf - v)) * inv_m_ + g_; }
  T inv_m_{T(1.0)}, k_{}, b_{}, r_{}, g_{};
  FineGain dt_{}, half_dt_{}, sixth_dt_{};
  T xv_{}, vv_{};
};

// Virtual mass for the PUMA's admittance mode (section 3.2.1, eq. 3.6-3.8): the hand force from the
// F/T sensor accelerates a mass (with viscous damping and optional gravity on z); the PUMA follows
// its position. Semi-implicit Euler; the speed is limited as a vector (direction preserved).
template <class T>
class VirtualMass {
 public:
  VirtualMass() = default;
  VirtualMass(const MassParams& p, double dt_s)
      : inv_m_(T(1.0 / p.mass_kg)), b_(T(p.b_nspm)), g_(T(p.gravity_mps2)), vmax_(p.max_speed_mps), dt_(dt_s) {}
  void reset(const std::array<T, 3>& x) {
    x_ = x;
    v_ = {};
    a_ = {};
  }
  void step(const std::array<T, 3>& f_hand_n) {
    for (int i = 0; i < 3; ++i) {
      a_[i] = (f_hand_n[i] - b_ * v_[i]) * inv_m_ + (i == 2 ? g_ : T(0.0));
      v_[i] = v_[i] + scalar::mul(a_[i], dt_);
    }
    double n2 = 0.0;
    for (const T& vi : v_) n2 += scalar::to_double(vi) * scalar::to_double(vi);
    if (n2 > vmax_ * vmax_) {
      const T s = T(vmax_ / std::sqrt(n2));
      for (T& vi : v_) vi = vi * s;
    }
    for (int i = 0; i < 3; ++i) x_[i] = x_[i] + scalar::mul(v_[i], dt_);
  }
  const std::array<T, 3>& position() const { return x_; }
  const std::array<T, 3>& velocity() const { return v_; }
  const std::array<T, 3>& acceleration() const { return a_; }

 private:
  T inv_m_{T(1.0)}, b_{}, g_{};
  double vmax_ = 0.5;
  FineGain dt_{};
  std::array<T, 3> x_{}, v_{}, a_{};
};

// Dynamic wall for the clay (section 5.3.3). The surface starts at the scene's position and is
// replaced by each streamed update. Elastic below the yield force; above it the surface gives way
// with the finger so that the force stays at the yield force (plastic: it does not come back).
// After the first streamed update, an update older than stale_hold_s is held, and the force then
// fades out linearly over stale_fade_s (a host that stopped streaming leaves no stuck wall).
template <class T>
class Clay {
 public:
  Clay() = default;
  explicit Clay(const ClayParams& p)
      : surf_(T(p.pos_m)),
        s_(side_sign<T>(p.side)),
        k_(T(p.k_npm)),
        b_(T(p.b_nspm)),
        yield_(T(p.yield_force_n)),
        yield_pen_(T(p.k_npm > 0.0 ? p.yield_force_n / p.k_npm : 0.0)),
        hold_s_(p.stale_hold_s),
        fade_s_(p.stale_fade_s) {}

  void set_surface(T pos_m) {
    surf_ = pos_m;
    age_s_ = 0.0;
    streaming_ = true;
  }
  T force(T x, T v, double dt_s) {
    if (streaming_) age_s_ += dt_s;
    const T pen = s_ * (surf_ - x);
    if (!(T(0.0) < pen)) return T(0.0);
    T spring = k_ * pen;
    if (yield_ < spring) {  // plastic flow: the surface moves with the finger
      surf_ = x + s_ * yield_pen_;
      spring = yield_;
      ++plastic_ticks_;
    }
    T f = spring - b_ * s_ * v;
    if (f < T(0.0)) f = T(0.0);
    if (yield_ < f) f = yield_;
    return s_ * f * T(fade());
  }
  double fade() const {
    if (!streaming_ || age_s_ <= hold_s_) return 1.0;
    if (fade_s_ <= 0.0) return 0.0;
    const double r = 1.0 - (age_s_ - hold_s_) / fade_s_;
    return r > 0.0 ? r : 0.0;
  }
  bool stale() const { return streaming_ && age_s_ > hold_s_; }
  T surface() const { return surf_; }
  unsigned plastic_ticks() const { return plastic_ticks_; }

 private:
  T surf_{}, s_{T(1.0)}, k_{}, b_{}, yield_{}, yield_pen_{};
  double hold_s_ = 0.05, fade_s_ = 0.2, age_s_ = 0.0;
  bool streaming_ = false;
  unsigned plastic_ticks_ = 0;
};

}  // namespace exo::control
