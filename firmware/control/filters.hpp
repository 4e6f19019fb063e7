// First-order low-pass by Tustin's method and the velocity estimate built on it (dissertation
// section 2.2.4: "the filter with 5 Hz cutoff frequency was digitally implemented using Tustin's
// approximation"; section 4.4: backward difference cascaded with a first-order low-pass).
//
// H(s) = wc / (s + wc), s -> (2/T) (z - 1)/(z + 1) with the cutoff pre-warped so that the
// discrete filter is exactly -3 dB at cutoff_hz:  y[n] = a y[n-1] + b (u[n] + u[n-1]),
// a = (1 - w T/2) / (1 + w T/2), b = (w T/2) / (1 + w T/2), w = (2/T) tan(pi fc T).
// The coefficients are computed in double (at configuration time) and stored in the scalar.
//
// A cutoff of 0 disables the filter (y = u): the stability analysis models both cases.
#pragma once
#include <cmath>
#include <numbers>

#include "firmware/core/fixed_point.hpp"

namespace exo::control {

struct LowpassCoeffs {
  double a = 0.0;
  double b = 0.5;
  bool bypass = true;
};

inline LowpassCoeffs tustin_lowpass(double cutoff_hz, double dt_s) {
  LowpassCoeffs c{};
  if (!(cutoff_hz > 0.0) || !(dt_s > 0.0) || cutoff_hz >= 0.5 / dt_s) return c;  // bypass
  const double w = 2.0 / dt_s * std::tan(std::numbers::pi * cutoff_hz * dt_s);
  const double h = w * dt_s / 2.0;
  c.a = (1.0 - h) / (1.0 + h);
  c.b = h / (1.0 + h);
  c.bypass = false;
  return c;
}

// A sample interval [s] and its reciprocal, formed once for all the differences taken over it
// (one division a tick, not one per difference): inv_s = 1 / s (the bits each difference's own
// division gives); s <= 0 or NaN: none measured.
struct SampleInterval {
  double s = 0.0;
  double inv_s = 0.0;
  static constexpr SampleInterval of(double s) { return {s, s > 0.0 ? 1.0 / s : 0.0}; }
};

template <class T>
class TustinLowpass {
 public:
  TustinLowpass() = default;
  TustinLowpass(double cutoff_hz, double dt_s) { configure(cutoff_hz, dt_s); }
  void configure(double cutoff_hz, double dt_s) {
    const LowpassCoeffs c = tustin_lowpass(cutoff_hz, dt_s);
    a_ = T(c.a);
    b_ = T(c.b);
    bypass_ = c.bypass;
  }
  // Starts at a steady state (no step on the first sample).
  void reset(T u) {
    u_prev_ = u;
    y_ = u;
  }
  T update(T u) {
    if (bypass_) {
      y_ = u;
    } else {
      y_ = a_ * y_ + b_ * (u + u_prev_);
    }
    u_prev_ = u;
    return y_;
  }
  T value() const { return y_; }
  bool bypass() const { return bypass_; }

 private:
  T a_{};
  T b_{};
  bool bypass_ = true;
  T u_prev_{};
  T y_{};
};

// Velocity estimate: backward difference (x[n] - x[n-1]) / T, then the Tustin low-pass.
template <class T>
class FilteredDifferentiator {
 public:
  FilteredDifferentiator() = default;
  FilteredDifferentiator(double cutoff_hz, double dt_s) { configure(cutoff_hz, dt_s); }
  void configure(double cutoff_hz, double dt_s) {
    lp_.configure(cutoff_hz, dt_s);
    inv_dt_ = T(dt_s > 0.0 ? 1.0 / dt_s : 0.0);
  }
  void reset(T x) {
    x_prev_ = x;
    lp_.reset(T(0.0));
    primed_ = true;
  }
  T update(T x) { return step((x - x_prev_) * inv_dt_, x); }
  // With the interval since the previous sample as measured (a skipped slot makes it 2 T): the
  // difference is over the time that really passed. The low-pass keeps its per-sample
  // coefficients (designed for T): one late sample shifts it by a sample, it does not scale it.
  T update(T x, double dt_s) { return update(x, SampleInterval::of(dt_s)); }
  T update(T x, const SampleInterval& dt) {
    if (!(dt.s > 0.0)) return update(x);
    return step((x - x_prev_) * T(dt.inv_s), x);
  }
  T value() const { return lp_.value(); }

 private:
  T step(T w, T x) {
    if (!primed_) {
      reset(x);
      w = T(0.0);
    }
    x_prev_ = x;
    return lp_.update(w);
  }
  TustinLowpass<T> lp_{};
  T inv_dt_{};
  T x_prev_{};
  bool primed_ = false;
};

}  // namespace exo::control
