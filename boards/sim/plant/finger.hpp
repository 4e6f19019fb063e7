// The finger (and the hand behind it) along one coordinate: a rigid mass driven by the hand's
// impedance toward an intended position, or by an intended force, plus the coil's force.
//   m x'' = F_coil + K (x_int - x) + B (v_int - v)      (position intent)
//   m x'' = F_coil + F_int - B v                         (force intent)
// m is the fingertip's effective mass (21.5 g, dissertation section 4.3, after Hajian & Howe).
// K, B model the hand's impedance: flat (spring) at low frequency, mass-dominated (+40 dB/dec)
// above sqrt(K/m), the shape Kazerooni and Her measured (section 3.1). Values: assumptions.
#pragma once
#include <cmath>

#include "boards/sim/plant/pair.hpp"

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

  // One step of length dt with the inputs held, integrated exactly: the system is linear, so
  // x(t + dt) = Phi x(t) + Gamma u with Phi = e^(A dt) (computed once per dt, parameters and mode).
  void step(double dt, double coil_force_n, double intent, bool force_mode, double intent_vel = 0.0) {
    prepared_ = false;  // one mode's coefficients may change: prepare(dt) checks both again
    prepare(dt, force_mode);
    advance(coil_force_n, intent, force_mode, intent_vel);
  }
  // step() in two parts, for a caller that steps many times with dt and p unchanged: prepare
  // both modes' coefficients once, then advance each step. Both modes' are checked only when dt
  // or p's mass, damping or stiffness differ from the last call's (two pair compares).
  void prepare(double dt) {
    const D2 dt_k = {dt, p.stiffness_npm}, m_b = {p.mass_kg, p.damping_nspm};
    if (!prepared_ || !both_equal(dt_k, prepared_dt_k_, m_b, prepared_m_b_)) [[unlikely]] prepare_both(dt);
  }
  void advance(double coil_force_n, double intent, bool force_mode, double intent_vel = 0.0) {
    // The held force: the coil's, the hand's intended force or its spring's pull toward the
    // intent (K x_int + B v_int), per unit mass. Each mode's path with its own coefficients
    // (GCC indexed zoh_ by the mode's bool in the one path: five instructions a step).
    if (force_mode)
      advance_by(zoh_[1], (coil_force_n + intent) / p.mass_kg);
    else
      advance_by(zoh_[0], (coil_force_n + (p.stiffness_npm * intent + p.damping_nspm * intent_vel)) / p.mass_kg);
  }

 private:
  struct Zoh;
  // prepare(dt)'s check of both modes (out of line: the caller's common path is the compare).
  [[gnu::noinline]] void prepare_both(double dt) {
    prepare(dt, false);
    prepare(dt, true);
    prepared_dt_k_ = D2{dt, p.stiffness_npm};
    prepared_m_b_ = D2{p.mass_kg, p.damping_nspm};
    prepared_ = true;
  }
  [[gnu::always_inline]] void advance_by(const Zoh& z, double u) {
    // Position and velocity at once, lanes 0 and 1 (GCC's vector extension, SSE2 on x86-64): in
    // lane i the same operations in the same order as its row, Phi_i0 x + Phi_i1 v + Gamma_i u.
    const D2 x = {s.pos_m, s.pos_m}, v = {s.vel_mps, s.vel_mps}, uu = {u, u};
    const D2 next = z.col_x * x + z.col_v * v + z.col_u * uu;
    s.pos_m = next[0];
    s.vel_mps = next[1];
    // The finger's joint range is a hard stop: it absorbs the motion (inelastic). (|x| > range
    // is x > range or x < -range, for any range and x, NaN too: one compare in the common case.)
    if (std::fabs(s.pos_m) > p.range_m) [[unlikely]] {
      if (s.pos_m > p.range_m) {
        s.pos_m = p.range_m;
        if (s.vel_mps > 0) s.vel_mps = 0;
      } else if (s.pos_m < -p.range_m) {
        s.pos_m = -p.range_m;
        if (s.vel_mps < 0) s.vel_mps = 0;
      }
    }
  }

  void prepare(double dt, bool force_mode) {
    Zoh& z = zoh_[force_mode ? 1 : 0];
    const double k = force_mode ? 0.0 : p.stiffness_npm;
    if (z.dt != dt || z.k != k || z.b != p.damping_nspm || z.m != p.mass_kg) z.compute(dt, k, p.damping_nspm, p.mass_kg);
  }
  // e^(M dt) of M = [[0, 1, 0], [-k/m, -b/m, 1], [0, 0, 0]] by Taylor series after scaling (the
  // norm below 1/2, 14 terms: below 1e-16) and squaring: Phi is its top-left 2x2, Gamma the top
  // right column, kept by column (Phi's first, Phi's second, Gamma).
  struct Zoh {
    double dt = -1, k = -1, b = -1, m = -1;
    D2 col_x{}, col_v{}, col_u{};
    void compute(double dt_s, double k_npm, double b_nspm, double m_kg) {
      dt = dt_s;
      k = k_npm;
      b = b_nspm;
      m = m_kg;
      double a[9] = {0, dt_s, 0, -k_npm / m_kg * dt_s, -b_nspm / m_kg * dt_s, dt_s, 0, 0, 0};
      double norm = 0;
      for (double x : a) norm = norm > (x < 0 ? -x : x) ? norm : (x < 0 ? -x : x);
      int squarings = 0;
      while (norm > 0.5) {
        norm *= 0.5;
        ++squarings;
      }
      const double sc = 1.0 / static_cast<double>(1u << squarings);
      for (double& x : a) x *= sc;
      double e[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, term[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
      for (int n = 1; n <= 14; ++n) {
        double t2[9];
        mul(term, a, t2);
        for (int i = 0; i < 9; ++i) e[i] += (term[i] = t2[i] / n);
      }
      for (int q = 0; q < squarings; ++q) {
        double t2[9];
        mul(e, e, t2);
        for (int i = 0; i < 9; ++i) e[i] = t2[i];
      }
      col_x = D2{e[0], e[3]};
      col_v = D2{e[1], e[4]};
      col_u = D2{e[2], e[5]};
    }
    static void mul(const double* x, const double* y, double* r) {
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) r[i * 3 + j] = x[i * 3] * y[j] + x[i * 3 + 1] * y[3 + j] + x[i * 3 + 2] * y[6 + j];
    }
  };
  Zoh zoh_[2];  // position intent, force intent
  // What prepare(dt) last prepared both modes for (valid while prepared_: step() clears it).
  D2 prepared_dt_k_{}, prepared_m_b_{};
  bool prepared_ = false;
};

}  // namespace exo::sim
