// A scripted intent: keyframes (time, value) joined by straight lines, optionally with a sine on
// top. Fixed capacity, no heap: a scenario fills it once at open().
#pragma once
#include <array>
#include <cmath>
#include <cstddef>

#include "boards/sim/plant/turns.hpp"

namespace exo::sim {

template <std::size_t Dim>
struct IntentKey {
  double t_s = 0.0;
  std::array<double, Dim> value{};
  bool force_mode = false;  // finger only: value is an intended force [N], not a position [m]
};

template <std::size_t Dim, std::size_t Cap = 32>
class IntentScript {
 public:
  using Key = IntentKey<Dim>;
  static constexpr std::size_t kCapacity = Cap;

  bool add(const Key& k) {
    if (n_ == Cap) return false;
    if (n_ > 0 && k.t_s < keys_[n_ - 1].t_s) return false;  // times must not go backwards
    keys_[n_++] = k;
    return true;
  }
  void clear() {
    n_ = 0;
    seg_ = 1;
  }
  std::size_t size() const { return n_; }

  // Sine overlay on every component: amplitude, frequency, from t0 on.
  void set_sine(const std::array<double, Dim>& amp, double freq_hz, double t0_s) {
    sine_amp_ = amp;
    sine_hz_ = freq_hz;
    sine_t0_ = t0_s;
  }

  // Value at time t (before the first key: the first key; after the last: the last).
  std::array<double, Dim> value(double t) const {
    if (n_ == 0) return add_sine(std::array<double, Dim>{}, t);
    if (t <= keys_[0].t_s) return add_sine(keys_[0].value, t);
    return interpolate(segment(t), t);
  }

  // Whether the intent is a force at time t: the mode of the last key at or before t (of the
  // first key before it).
  bool force_mode(double t) const {
    if (n_ == 0) return false;
    if (t > keys_[0].t_s) return keys_[segment(t) - 1].force_mode;
    bool m = keys_[0].force_mode;  // at the first key's time (keys may share it) or before it
    for (std::size_t i = 0; i < n_ && keys_[i].t_s <= t; ++i) m = keys_[i].force_mode;
    return m;
  }

  // value(t) and force_mode(t) at once (the segment looked up once).
  struct Sample {
    std::array<double, Dim> value;
    bool force_mode;
  };
  Sample sample(double t) const {
    if (n_ == 0 || !(t > keys_[0].t_s)) return {value(t), force_mode(t)};
    const std::size_t i = segment(t);
    return {interpolate(i, t), keys_[i - 1].force_mode};
  }

 private:
  // For t after the first key: the first i in [1, n) with t < keys_[i].t_s (t in the segment from
  // key i - 1 to key i), n when there is none (t at or after the last key). The segment of the
  // last call is tried first (time moves forward, so it is nearly always the one); on a miss, the
  // keys are searched from the start.
  std::size_t segment(double t) const {
    const std::size_t c = seg_;
    if (c < n_ && t < keys_[c].t_s && (c == 1 || keys_[c - 1].t_s <= t)) return c;  // c >= 1 always
    if (c == n_ && keys_[n_ - 1].t_s <= t) return c;
    std::size_t i = 1;
    while (i < n_ && !(t < keys_[i].t_s)) ++i;
    seg_ = i;
    return i;
  }
  // The value in segment i (of segment(t)) at t, the sine added.
  std::array<double, Dim> interpolate(std::size_t i, double t) const {
    if (i == n_) return add_sine(keys_[n_ - 1].value, t);
    const Key& a = keys_[i - 1];
    const Key& b = keys_[i];
    if (a.force_mode != b.force_mode) return add_sine(a.value, t);  // a mode change is a step
    const double span = b.t_s - a.t_s;
    const double w = span > 0 ? (t - a.t_s) / span : 1.0;
    std::array<double, Dim> v{};
    for (std::size_t d = 0; d < Dim; ++d) v[d] = a.value[d] + w * (b.value[d] - a.value[d]);
    return add_sine(v, t);
  }
  std::array<double, Dim> add_sine(std::array<double, Dim> v, double t) const {
    if (sine_hz_ <= 0 || t < sine_t0_) return v;
    const double s = sin_turns(sine_hz_ * (t - sine_t0_));  // sin(2 pi f (t - t0))
    for (std::size_t d = 0; d < Dim; ++d) v[d] += sine_amp_[d] * s;
    return v;
  }
  std::array<Key, Cap> keys_{};
  std::size_t n_ = 0;
  mutable std::size_t seg_ = 1;  // segment()'s last answer, in [1, n] (a hint: checked at every use)
  std::array<double, Dim> sine_amp_{};
  double sine_hz_ = 0.0;
  double sine_t0_ = 0.0;
};

}  // namespace exo::sim
