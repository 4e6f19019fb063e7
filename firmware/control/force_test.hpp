// The coil's commissioning signal (Fig. 2-2, force bandwidth): a commanded force that does not
// depend on the finger, a sine or a linear chirp, sampled once per tick by the haptics glue in
// place of the scene. The coil command's clamps (9.4 N, 5 A) and slew limit still apply.
#pragma once
#include <cmath>

namespace exo::control {

struct ForceTestSignal {
  enum class Kind { kOff, kSine, kChirp };
  Kind kind = Kind::kOff;
  double amp_n = 0.0;
  double f0_hz = 0.0;       // the sine's frequency; the chirp's start
  double f1_hz = 0.0;       // the chirp's end
  double duration_s = 1.0;  // the chirp's sweep time (it holds f1 afterwards)

  bool on() const { return kind != Kind::kOff; }
  // The force at time t since the test started [N]: amp sin(phase(t)).
  double at(double t_s) const {
    constexpr double kTwoPi = 6.283185307179586;
    if (kind == Kind::kSine) return amp_n * std::sin(kTwoPi * f0_hz * t_s);
    if (kind != Kind::kChirp) return 0.0;
    const double d = duration_s > 0 ? duration_s : 1.0;
    const double ts = t_s < d ? t_s : d;
    // Linear sweep f(t) = f0 + (f1 - f0) t / d; the phase is its integral (continuous after d).
    const double phase = f0_hz * ts + 0.5 * (f1_hz - f0_hz) * ts * ts / d + f1_hz * (t_s - ts);
    return amp_n * std::sin(kTwoPi * phase);
  }
};

}  // namespace exo::control
