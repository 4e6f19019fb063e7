// The finger (and the hand behind it) along one coordinate: a rigid mass driven by the hand's
// impedance toward an intended position, or by an intended force, plus the coil's force.
//   m x'' = F_coil + K (x_int - x) + B (v_int - v)      (position intent)
//   m x'' = F_coil + F_int - B v                         (force intent)
// m is the fingertip's effective mass (21.5 g, dissertation section 4.3, after Hajian & Howe).
// K, B model the hand's impedance: flat (spring) at low frequency, mass-dominated (+40 dB/dec)
// above sqrt(K/m), the shape Kazerooni and Her measured (section 3.1). Values: assumptions.
#pragma once

namespace exo::sim {

struct FingerParams {
  double mass_kg = 0.0215;
  double damping_nspm = 1.5;     // [A] gives zeta ~0.7 with the stiffness below
  double stiffness_npm = 50.0;   // [A] natural frequency sqrt(K/m) ~ 48 rad/s
  double range_m = 0.08;         // [A] travel either side of home (joint limit, hard stop)
};

struct FingerState {
  double pos_m = 0.0;
  double vel_mps = 0.0;
};

class Finger {
 public:
  FingerParams p{};
  FingerState s{};

  // The hand's (muscles') force on the finger in the current state: its reaction pushes the palm.
  double muscle_force_n(double intent, bool force_mode, double intent_vel = 0.0) const {
    return force_mode ? intent - p.damping_nspm * s.vel_mps
                      : p.stiffness_npm * (intent - s.pos_m) + p.damping_nspm * (intent_vel - s.vel_mps);
  }

  // One step of length dt with the inputs held (classical RK4: the system is linear, so this
  // is accurate to O(dt^5) per step and the analytic tests can use tight tolerances).
  void step(double dt, double coil_force_n, double intent, bool force_mode, double intent_vel = 0.0) {
    auto acc = [&](double x, double v) {
      const double hand = force_mode ? intent - p.damping_nspm * v
                                     : p.stiffness_npm * (intent - x) + p.damping_nspm * (intent_vel - v);
      return (coil_force_n + hand) / p.mass_kg;
    };
    const double x = s.pos_m, v = s.vel_mps;
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * dt * k1v, k2v = acc(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v);
    const double k3x = v + 0.5 * dt * k2v, k3v = acc(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v);
    const double k4x = v + dt * k3v, k4v = acc(x + dt * k3x, v + dt * k3v);
    s.pos_m = x + dt / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    s.vel_mps = v + dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    // The finger's joint range is a hard stop: it absorbs the motion (inelastic).
    if (s.pos_m > p.range_m) {
      s.pos_m = p.range_m;
      if (s.vel_mps > 0) s.vel_mps = 0;
    } else if (s.pos_m < -p.range_m) {
      s.pos_m = -p.range_m;
      if (s.vel_mps < 0) s.vel_mps = 0;
    }
  }
};

}  // namespace exo::sim
