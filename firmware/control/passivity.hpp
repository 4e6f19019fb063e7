// Time-domain passivity observer and controller on the coil port (Hannaford & Ryu 2002).
// f: the force the device puts on the finger [N], x: the finger position [m]. Under the
// zero-order hold the force f(n-1) acts while the finger moves from x(n-1) to x(n), so the
// energy the scene (the environment behind the coil) has absorbed is, exactly,
//   E(n) = E(n-1) - f(n-1) (x(n) - x(n-1))        (T sum(-f v) with v the backward difference).
// It uses the raw position difference, not the filtered velocity: a 5 Hz filter would hide the
// very oscillation the observer is there to see. When E < 0 the scene has produced energy: the
// controller adds the damping alpha = -E / (T v^2) (capped at alpha_max), f <- f - alpha v,
// which dissipates the excess over the next period. A deficit beyond fault_energy_j that the
// capped damping cannot remove is reported (tripped()).
#pragma once
#include "firmware/core/fixed_point.hpp"

namespace exo::control {

struct PassivityParams {
  double dt_s = 1e-3;
  double alpha_max_nspm = 40.0;   // damping the finger tolerates without leaving the field [assumption]
  double fault_energy_j = 0.05;   // energy deficit that latches the guard fault [assumption]
  double min_speed_mps = 1e-3;    // below this v^2 is noise: no damping is computed
  bool enabled = true;
  double deadband_j = 1e-4;       // the observer's noise floor [assumption; passive sim contacts stay within 7e-5 J]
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
    f_prev_ = 0.0;
    primed_ = false;
    tripped_ = false;
  }
  // One tick: the scene's force for this tick and the finger position now; returns the force
  // to apply (with the added damping). dt_s: the interval since the previous tick as measured
  // (the velocity and the damping that removes the excess within it); 0: the configured period.
  T update(T force_n, T pos_m, double dt_s = 0.0) {
    const double dt = dt_s > 0.0 ? dt_s : p_.dt_s;
    const double f = scalar::to_double(force_n);
    const double x = scalar::to_double(pos_m);
    if (!primed_) {
      x_prev_ = x;
      primed_ = true;
    }
    const double dx = x - x_prev_;
    x_prev_ = x;
    e_j_ -= f_prev_ * dx;
    const double v = dx / dt;
    alpha_ = 0.0;
    double out = f;
    // Free space stays free: where the scene renders no force there is no contact to make
    // passive, and a damping there would be a drag on the free finger (the deficit waits). The
    // deficit within the dead band is the observer's own noise (the position's noise times the
    // force), not energy the scene made: left alone, so a resting contact does not buzz.
    const double excess = e_j_ + p_.deadband_j;
    if (p_.enabled && excess < 0.0 && f != 0.0 && v * v > p_.min_speed_mps * p_.min_speed_mps) {
      alpha_ = -excess / (dt * v * v);
      if (alpha_ > p_.alpha_max_nspm) alpha_ = p_.alpha_max_nspm;
      out = f - alpha_ * v;
    }
    if (p_.enabled && e_j_ < -p_.fault_energy_j) tripped_ = true;
    f_prev_ = out;
    return T(out);
  }
  double energy_j() const { return e_j_; }
  double damping_nspm() const { return alpha_; }
  bool tripped() const { return tripped_; }

 private:
  PassivityParams p_{};
  double e_j_ = 0.0;
  double alpha_ = 0.0;
  double f_prev_ = 0.0;
  double x_prev_ = 0.0;
  bool primed_ = false;
  bool tripped_ = false;
};

}  // namespace exo::control
