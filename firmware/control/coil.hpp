// Coil force control (dissertation sections 2.2.1 and 4.3.3): the virtual force between the finger
// and the device (eq. 4.23) becomes a coil current through F = k i (eq. 2.1: k = 1.88 N/A),
// clamped at the coil's 9.4 N and the amplifier's 5 A (the sign, i.e. the direction, is kept),
// slew-limited, and zero whenever the PSD says the coil is out of the field.
#pragma once
#include "firmware/core/fixed_point.hpp"

namespace exo::control {

// Eq. 4.23: F_v = B_v (x_h' - x_r') + K_v (x_h - x_r) (the printed K_v, K_p stand for B_v, K_v).
template <class T>
T coupling_force(T k_npm, T b_nspm, T xh_m, T xr_m, T vh_mps, T vr_mps) {
  return b_nspm * (vh_mps - vr_mps) + k_npm * (xh_m - xr_m);
}

struct CoilParams {
  double n_per_a = 1.88;          // [D eq. 2.1] (the board passes rig::kCoilNPerA)
  double max_current_a = 5.0;     // [D 2.2.1]
  double max_force_n = 9.4;       // [D eq. 2.1]
  double slew_a_per_s = 2000.0;   // 2 A per 1 ms tick [assumption; the coil's L/R is in the kHz range]
  double dt_s = 1e-3;
};

template <class T>
class CoilCommand {
 public:
  void configure(const CoilParams& p) {
    p_ = p;
    inv_k_ = T(1.0 / p.n_per_a);
    max_i_ = T(p.max_current_a);
    max_f_ = T(p.max_force_n);
    max_step_ = T(p.slew_a_per_s * p.dt_s);
  }
  void reset() { i_ = T(0.0); }
  // Force on the finger [N] -> current command [A]. in_field false: zero at once (no slew).
  T update(T force_n, bool in_field) {
    if (!in_field) {
      i_ = T(0.0);
      clamped_ = false;
      return i_;
    }
    const T f = scalar::clamp(force_n, -max_f_, max_f_);
    clamped_ = !(f == force_n);
    const T target = scalar::clamp(f * inv_k_, -max_i_, max_i_);
    const T step = scalar::clamp(target - i_, -max_step_, max_step_);
    i_ = i_ + step;
    return i_;
  }
  T current() const { return i_; }
  bool clamped() const { return clamped_; }  // the last request was above the force limit
  T force() const { return i_ * T(p_.n_per_a); }

 private:
  CoilParams p_{};
  T inv_k_{}, max_i_{}, max_f_{}, max_step_{};
  T i_{};
  bool clamped_ = false;
};

// Coil thermal protection (I^2 t): the integral of i^2 - i_cont^2 (never below zero) must stay
// under limit_a2s. Defaults [assumption]: 2 A continuous, 5 A for 2 s from cold.
struct CoilThermalParams {
  double continuous_a = 2.0;
  double limit_a2s = (5.0 * 5.0 - 2.0 * 2.0) * 2.0;
};

class CoilThermal {
 public:
  explicit CoilThermal(CoilThermalParams p = {}) : p_(p) {}
  // Returns false once the limit is exceeded (and stays so until reset()).
  bool update(double current_a, double dt_s) {
    acc_ += (current_a * current_a - p_.continuous_a * p_.continuous_a) * dt_s;
    if (acc_ < 0.0) acc_ = 0.0;
    if (acc_ > p_.limit_a2s) tripped_ = true;
    return !tripped_;
  }
  double accumulated_a2s() const { return acc_; }
  bool tripped() const { return tripped_; }
  // After the fault was cleared: tripped again only while the integral is still over the limit
  // (a hot coil stays faulted until it has cooled; the integral is kept).
  void rearm() { tripped_ = acc_ > p_.limit_a2s; }
  void reset() {
    acc_ = 0.0;
    tripped_ = false;
  }

 private:
  CoilThermalParams p_;
  double acc_ = 0.0;
  bool tripped_ = false;
};

}  // namespace exo::control
