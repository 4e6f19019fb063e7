// Stability of a sampled virtual wall on a finger (dissertation section 4.4), computed exactly for
// the law the firmware implements, plus the closed forms beside it.
//
// Model. Finger: Mh x'' + Bh x' + Kh x = -u (x: penetration into the wall), continuous, with the
// force u held between samples (zero-order hold). Controller, at each tick n, as implemented in
// filters.hpp / environments.hpp / haptics.cpp: w[n] = (x[n] - x[n-1]) / T (backward difference),
// y[n] = Tustin low-pass of w at filter_hz (or y = w when filter_hz = 0), u[n] = K x[n] + B y[n].
// Computation delay delay_s = (m + delta) T: during [nT, nT + delta T) the finger feels u[n-m-1],
// then u[n-m]. The closed-loop map z[n+1] = A z[n] has the state
// z = [x, x', x[n-1], w[n-1], y[n-1], u[n-1] .. u[n-m-1]]; the wall is stable iff the spectral
// radius of A is below 1. K_max(B) is found by bisection on K.
//
// Closed forms: eq. 4.34 (Routh-Hurwitz on the dissertation's approximate characteristic
// equation): B + K T/2 + K tau < Bh coth(Bh T / (2 Mh)), tau = 1 / (2 pi filter_hz); and
// Colgate & Brown's passivity bound K < 2 (Bh - |B|) / T.
//
// No heap: fixed-capacity Eigen matrices, so the firmware may call it (at init: admission.hpp).
#pragma once
#include <cstddef>

namespace exo::control {

struct FingerModel {
  double mass_kg = 0.05;
  double damping_nspm = 2.0;
  double stiffness_npm = 0.0;
  bool operator==(const FingerModel&) const = default;
};

struct LoopModel {
  double dt_s = 1e-3;
  double filter_hz = 0.0;  // velocity low-pass cutoff; 0 = none
  double delay_s = 0.0;    // computation delay (0 <= delay_s <= kMaxDelayTicks * dt_s)
  bool operator==(const LoopModel&) const = default;
};

inline constexpr int kMaxDelayTicks = 4;
inline constexpr int kMaxStates = 5 + kMaxDelayTicks + 1;

struct StabilityResult {
  double k_max_npm = 0.0;          // exact limit (bisection on the spectral radius)
  double eq434_npm = 0.0;          // dissertation eq. 4.34
  double colgate_brown_npm = 0.0;  // 2 (Bh - |B|) / T, the passivity bound (may be <= 0)
  bool ok = false;                 // false: bad parameters (no limit computed)
};

// Spectral radius of the closed-loop map for a wall (K, B). Returns a negative value on bad input.
double spectral_radius(const FingerModel& f, const LoopModel& l, double k_npm, double b_nspm);

// Dimension of the state and the matrix itself (row-major into out[kMaxStates * kMaxStates]).
int closed_loop_matrix(const FingerModel& f, const LoopModel& l, double k_npm, double b_nspm, double* out);

// Largest K (to rel_tol) with spectral radius < 1 for the damping B; k_cap bounds the search.
StabilityResult stability_limits(const FingerModel& f, const LoopModel& l, double b_nspm, double k_cap_npm = 1e6,
                                 double rel_tol = 1e-6);

// The same limit from a guess (a neighbouring damping's K_max): brackets it by factors of 1.25
// around the guess, then bisects; about a third of stability_limits' spectral radii when the
// guess is near (the admission table's build). Falls back to stability_limits far from it.
double k_max_near(const FingerModel& f, const LoopModel& l, double b_nspm, double k_guess_npm, double rel_tol = 1e-6);

double eq434_limit(const FingerModel& f, const LoopModel& l, double b_nspm);
double colgate_brown_limit(const FingerModel& f, const LoopModel& l, double b_nspm);

}  // namespace exo::control
