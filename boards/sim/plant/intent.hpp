// A scripted intent: keyframes (time, value) joined by straight lines, optionally with a sine on
// top. Fixed capacity, no heap: a scenario fills it once at open().
#pragma once
#include <array>
#include <cmath>
#include <cstddef>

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
  void clear() { n_ = 0; }
  std::size_t size() const { return n_; }

  // Sine overlay on every component: amplitude, frequency, from t0 on.
  void set_sine(const std::array<double, Dim>& amp, double freq_hz, double t0_s) {
    sine_amp_ = amp;
    sine_hz_ = freq_hz;
    sine_t0_ = t0_s;
  }

  // Value at time t (before the first key: the first key; after the last: the last).
  std::array<double, Dim> value(double t) const {
    std::array<double, Dim> v{};
    if (n_ == 0) return add_sine(v, t);
    if (t <= keys_[0].t_s) return add_sine(keys_[0].value, t);
    for (std::size_t i = 1; i < n_; ++i) {
      if (t < keys_[i].t_s) {
        const Key& a = keys_[i - 1];
        const Key& b = keys_[i];
        if (a.force_mode != b.force_mode) return add_sine(a.value, t);  // a mode change is a step
        const double span = b.t_s - a.t_s;
        const double w = span > 0 ? (t - a.t_s) / span : 1.0;
        for (std::size_t d = 0; d < Dim; ++d) v[d] = a.value[d] + w * (b.value[d] - a.value[d]);
        return add_sine(v, t);
      }
    }
    return add_sine(keys_[n_ - 1].value, t);
  }

  bool force_mode(double t) const {
    bool m = n_ > 0 ? keys_[0].force_mode : false;
    for (std::size_t i = 0; i < n_ && keys_[i].t_s <= t; ++i) m = keys_[i].force_mode;
    return m;
  }

 private:
  std::array<double, Dim> add_sine(std::array<double, Dim> v, double t) const {
    if (sine_hz_ <= 0 || t < sine_t0_) return v;
    const double s = std::sin(6.283185307179586 * sine_hz_ * (t - sine_t0_));
    for (std::size_t d = 0; d < Dim; ++d) v[d] += sine_amp_[d] * s;
    return v;
  }
  std::array<Key, Cap> keys_{};
  std::size_t n_ = 0;
  std::array<double, Dim> sine_amp_{};
  double sine_hz_ = 0.0;
  double sine_t0_ = 0.0;
};

}  // namespace exo::sim
