// The finger coil in the yoke's two fields, and its current amplifier.
//   F = n * l * B * i * 2 fields (dissertation eq. 2.1): 100 * 0.025 m * 0.3765 T * 2 = 1.8825 N/A,
//   9.41 N at the 5 A limit. The force falls off when the coil leaves the uniform field.
//   Amplifier: a current source whose output follows the command with the coil's L/R time
//   constant (di/dt = (i_cmd - i) / tau), clamped to the current limit.
//   Heating: lumped thermal mass, dT/dt = (i^2 R - (T - T_amb)/R_th) / C; I^2 t is integrated too.
#pragma once
#include <cmath>

namespace exo::sim {

struct CoilParams {
  double turns = 100.0;
  double length_in_field_m = 0.025;
  double field_t = 0.3765;
  double fields = 2.0;
  double current_limit_a = 5.0;
  double resistance_ohm = 1.4;     // [A] ~100 turns of 26 AWG (0.134 ohm/m) on a ~0.1 m turn
  double inductance_h = 0.2e-3;    // [A] tau = L/R ~ 0.14 ms: the "kilohertz range" of section 2.2.1
  double field_halfwidth_m = 3e-3; // [A] the coil stays in the uniform field for |e| <= this
  double field_falloff_m = 2e-3;   // [A] the force drops linearly to 0 over this distance beyond it
  double thermal_capacity_j_per_k = 8.0;  // [A] copper + thimble
  double thermal_resistance_k_per_w = 20.0; // [A] to the air
  double ambient_c = 25.0;
};

struct CoilState {
  double current_a = 0.0;
  double temp_c = 25.0;
  double i2t_a2s = 0.0;
};

class Coil {
 public:
  CoilParams p{};
  CoilState s{};

  double force_per_amp() const { return p.turns * p.length_in_field_m * p.field_t * p.fields; }

  // Fraction of the full field the coil sees at a misalignment e [m].
  double field_fraction(double misalignment_m) const {
    const double e = std::fabs(misalignment_m);
    if (e <= p.field_halfwidth_m) return 1.0;
    if (p.field_falloff_m <= 0) return 0.0;
    const double f = 1.0 - (e - p.field_halfwidth_m) / p.field_falloff_m;
    return f > 0 ? f : 0.0;
  }

  double force_n(double misalignment_m) const { return force_with(force_per_amp(), misalignment_m); }

  // One step with the command held. The L/R lag is integrated exactly (first-order system).
  void step(double dt, double current_cmd_a) {
    prepare(dt, current_cmd_a);
    advance(dt);
  }
  // step() in two parts, for a caller that steps many times with dt, p and the command
  // unchanged: prepare once, then advance each step (and prepared_force_n for force_n).
  void prepare(double dt, double current_cmd_a) {
    double cmd = current_cmd_a;
    if (cmd > p.current_limit_a) cmd = p.current_limit_a;
    if (cmd < -p.current_limit_a) cmd = -p.current_limit_a;
    cmd_a_ = cmd;
    force_per_amp_ = force_per_amp();
    // exp() only when the step, L or R changed (they are the same every step).
    if (dt != decay_dt_ || p.inductance_h != decay_l_ || p.resistance_ohm != decay_r_) {
      decay_dt_ = dt;
      decay_l_ = p.inductance_h;
      decay_r_ = p.resistance_ohm;
      const double tau = p.inductance_h / p.resistance_ohm;
      decay_ = tau > 0 ? std::exp(-dt / tau) : 0.0;
    }
  }
  void advance(double dt) {
    const double cmd = cmd_a_;
    const double a = decay_;
    s.current_a = cmd + (s.current_a - cmd) * a;
    const double i2 = s.current_a * s.current_a;
    s.i2t_a2s += i2 * dt;
    const double heat_w = i2 * p.resistance_ohm - (s.temp_c - p.ambient_c) / p.thermal_resistance_k_per_w;
    s.temp_c += dt * heat_w / p.thermal_capacity_j_per_k;
  }

  double prepared_force_n(double misalignment_m) const { return force_with(force_per_amp_, misalignment_m); }

 private:
  double force_with(double per_amp, double misalignment_m) const {
    return per_amp * s.current_a * field_fraction(misalignment_m);
  }
  double decay_dt_ = -1.0, decay_l_ = -1.0, decay_r_ = -1.0, decay_ = 0.0;
  double cmd_a_ = 0.0, force_per_amp_ = 0.0;  // prepare's: the command clamped, force_per_amp()
};

}  // namespace exo::sim
