// A scripted intent: keyframes (time, value) joined by straight lines, optionally with a sine on
// top. Fixed capacity, no heap: a scenario fills it once at open().
#pragma once
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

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
    seg_ = Segment{};
    stamp_ = next_stamp();
    return true;
  }
  void clear() {
    n_ = 0;
    seg_ = Segment{};
    stamp_ = next_stamp();
  }
  // Which change made the script what it is: a number no other change of a script of this type
  // (this Dim and Cap) had (a copy keeps the original's). Equal stamps, equal scripts: a caller
  // may keep a sample across calls while the stamp stays the one it was taken with.
  std::uint64_t stamp() const { return stamp_; }
  std::size_t size() const { return n_; }

  // Sine overlay on every component: amplitude, frequency, from t0 on.
  void set_sine(const std::array<double, Dim>& amp, double freq_hz, double t0_s) {
    sine_amp_ = amp;
    sine_hz_ = freq_hz;
    sine_t0_ = t0_s;
    stamp_ = next_stamp();
  }

  // Value at time t (before the first key: the first key; after the last: the last).
  std::array<double, Dim> value(double t) const {
    if (n_ == 0) return add_sine(std::array<double, Dim>{}, t);
    if (t <= keys_[0].t_s) return add_sine(keys_[0].value, t);
    return add_sine(in_segment(t), t);
  }

  // Whether the intent is a force at time t: the mode of the last key at or before t (of the
  // first key before it).
  bool force_mode(double t) const {
    if (n_ == 0) return false;
    if (t > keys_[0].t_s) return segment(t).mode;
    bool m = keys_[0].force_mode;  // at the first key's time (keys may share it) or before it
    for (std::size_t i = 0; i < n_ && keys_[i].t_s <= t; ++i) m = keys_[i].force_mode;
    return m;
  }

  // value(t) and force_mode(t) at once (the segment looked up once).
  struct Sample {
    std::array<double, Dim> value;
    bool force_mode;
  };
  // Inline where the last call's segment holds t (the plant's every step); elsewhere sample_at.
  [[gnu::always_inline]] Sample sample(double t) const {
    if (seg_.lo <= t && t < seg_.hi) [[likely]]  // never t <= keys_[0].t_s (locate's lo)
      return {add_sine(on_line(seg_, t), t), seg_.mode};
    return sample_at(t);
  }

  // For a caller that samples at many times in one span (the plant's run of steps): when the
  // segment of the last lookup holds both ends t0 <= t1 (then every t between, and no lookup
  // happens) and the sine is on at every t of the span or at none, a Run with which at(run, t) is
  // sample(t) for t in [t0, t1] by the same operations, with the segment's check and its held and
  // sine cases settled once for the span (valid while the script is unchanged). Else whole is
  // false: sample() each time.
  struct Run {
    bool whole = false;
    bool line = false;  // the segment's straight line (else its first value, held)
    bool sine = false;
  };
  Run run(double t0, double t1) const {
    Run r;
    if (!(seg_.lo <= t0 && t1 < seg_.hi)) return r;
    if (sine_hz_ <= 0 || t1 < sine_t0_) {
      r.sine = false;  // add_sine returns v at every t <= t1
    } else if (!(t0 < sine_t0_)) {
      r.sine = true;  // and at no t >= t0
    } else {
      return r;  // the sine begins within the span
    }
    r.whole = true;
    r.line = !seg_.held;
    return r;
  }
  [[gnu::always_inline]] Sample at(const Run& r, double t) const {
    std::array<double, Dim> v = seg_.a;
    if (r.line) {  // on_line's
      const double w = (t - seg_.t0) / seg_.span;
#pragma GCC unroll 3
      for (std::size_t d = 0; d < Dim; ++d) v[d] = seg_.a[d] + w * seg_.dv[d];
    }
    if (r.sine) {  // add_sine's
      const double s = sin_turns(sine_hz_ * (t - sine_t0_));
#pragma GCC unroll 3
      for (std::size_t d = 0; d < Dim; ++d) v[d] += sine_amp_[d] * s;
    }
    return {v, seg_.mode};
  }

 private:
  // The segment t is in, for t after the first key: from key i - 1 to key i for the first i in
  // [1, n) with t < keys_[i].t_s, else after the last key; what the value there takes from the
  // keys. That of the last call is kept (time moves forward, so it is nearly always the one) and
  // checked at every use: lo <= t < hi (no segment holds a t at or before the first key: see
  // locate); on a miss, the keys are searched from the start.
  struct Segment {
    double lo = 1.0, hi = 0.0;  // empty: no t is in it
    double t0 = 0.0, span = 0.0;
    std::array<double, Dim> a{}, dv{};  // key i - 1's value and key i's minus it
    bool held = true;   // a mode change (a step) or after the last key: the value is a
    bool mode = false;  // key i - 1's force_mode
  };
  [[gnu::noinline]] Sample sample_at(double t) const {
    if (n_ == 0 || !(t > keys_[0].t_s)) return {value(t), force_mode(t)};
    const std::array<double, Dim> v = in_segment(t);
    return {add_sine(v, t), seg_.mode};
  }
  const Segment& segment(double t) const {
    if (!(seg_.lo <= t && t < seg_.hi)) locate(t);
    return seg_;
  }
  void locate(double t) const {
    std::size_t i = 1;
    while (i < n_ && !(t < keys_[i].t_s)) ++i;
    const Key& a = keys_[i - 1];
    Segment s{};
    // From key i - 1's time on; from the double after keys_[0]'s when that is the same time (so
    // that no segment holds a t at or before the first key: value() gives the first key there).
    s.lo = a.t_s == keys_[0].t_s ? std::nextafter(a.t_s, HUGE_VAL) : a.t_s;
    s.a = a.value;
    s.mode = a.force_mode;
    if (i == n_) {
      s.hi = HUGE_VAL;
    } else {
      const Key& b = keys_[i];
      s.hi = b.t_s;
      s.t0 = a.t_s;
      s.span = b.t_s - a.t_s;  // > 0: a.t_s < t < b.t_s (no span-0 segment holds a t)
      s.held = a.force_mode != b.force_mode;
      for (std::size_t d = 0; d < Dim; ++d) s.dv[d] = b.value[d] - a.value[d];
    }
    seg_ = s;
  }
  // The straight line between the keys around t (t after the first key), the sine not added.
  std::array<double, Dim> in_segment(double t) const { return on_line(segment(t), t); }
  [[gnu::always_inline]] static std::array<double, Dim> on_line(const Segment& s, double t) {
    std::array<double, Dim> v = s.a;
    if (!s.held) {
      const double w = (t - s.t0) / s.span;
#pragma GCC unroll 3
      for (std::size_t d = 0; d < Dim; ++d) v[d] = s.a[d] + w * s.dv[d];
    }
    return v;
  }
  [[gnu::always_inline]] std::array<double, Dim> add_sine(std::array<double, Dim> v, double t) const {
    if (sine_hz_ <= 0 || t < sine_t0_) return v;
    const double s = sin_turns(sine_hz_ * (t - sine_t0_));  // sin(2 pi f (t - t0))
#pragma GCC unroll 3
    for (std::size_t d = 0; d < Dim; ++d) v[d] += sine_amp_[d] * s;
    return v;
  }
  // One count for every script of this type (each IntentScript<Dim, Cap> has its own; stamps are
  // compared between scripts of one type only; single-threaded, as the sim is): 0 is the stamp of
  // a script no change has touched.
  static std::uint64_t next_stamp() {
    static std::uint64_t last = 0;
    return ++last;
  }
  std::array<Key, Cap> keys_{};
  std::size_t n_ = 0;
  std::uint64_t stamp_ = 0;
  mutable Segment seg_{};  // segment()'s last answer
  std::array<double, Dim> sine_amp_{};
  double sine_hz_ = 0.0;
  double sine_t0_ = 0.0;
};

}  // namespace exo::sim
