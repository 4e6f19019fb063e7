// Time-domain passivity observer and controller on the coil port (Hannaford & Ryu 2002).
// f: the force the device puts on the finger [N], v: the finger velocity [m/s]. The environment
// (the virtual scene behind the coil) absorbs the power -f v; the observer integrates it,
// E(n) = T sum(-f v). When E < 0 the scene has produced energy: the controller adds the damping
// alpha = -E / (T v^2) (capped at alpha_max), f <- f - alpha v, which dissipates the excess.
// A deficit beyond fault_energy_j that the capped damping cannot remove is reported (tripped()).
#pragma once
#include "firmware/core/fixed_point.hpp"

namespace exo::control {

struct PassivityParams {
  double dt_s = 1e-3;
  double alpha_max_nspm = 40.0;   // damping the finger tolerates without leaving the field [assumption]
  double fault_energy_j = 0.05;   // energy deficit that latches the guard fault [assumption]
  double min_speed_mps = 1e-3;    // below this v^2 is noise: no damping is computed
  bool enabled = true;
};

template <class T>
class PassivityGuard {
 public:
  void configure(const PassivityParams& p) {
    p_ = p;
    reset();
  }
  void reset() {
    e_j_ = 0.0;
    alpha_ = 0.0;
    tripped_ = false;
  }
  T update(T force_n, T vel_mps) {
    const double f = scalar::to_double(force_n);
    const double v = scalar::to_double(vel_mps);
    e_j_ += -f * v * p_.dt_s;
    alpha_ = 0.0;
    if (!p_.enabled || e_j_ >= 0.0) return force_n;
    if (v * v > p_.min_speed_mps * p_.min_speed_mps) {
      alpha_ = -e_j_ / (p_.dt_s * v * v);
      if (alpha_ > p_.alpha_max_nspm) alpha_ = p_.alpha_max_nspm;
      e_j_ += alpha_ * v * v * p_.dt_s;
    }
    if (e_j_ < -p_.fault_energy_j) tripped_ = true;
    return T(f - alpha_ * v);
  }
  double energy_j() const { return e_j_; }
  double damping_nspm() const { return alpha_; }
  bool tripped() const { return tripped_; }

 private:
  PassivityParams p_{};
  double e_j_ = 0.0;
  double alpha_ = 0.0;
  bool tripped_ = false;
};

}  // namespace exo::control
