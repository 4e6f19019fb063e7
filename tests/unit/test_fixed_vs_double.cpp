// Every law in q16_16 against the same law in double, over randomised inputs. Inputs and
// parameters are first rounded to the q16_16 grid and both versions get the rounded values, so the
// measured error is the fixed-point arithmetic's own (rounding of products, the sin/cos table,
// coefficient rounding, recursion). Each bound is stated beside its test with its reason.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "firmware/control/coil.hpp"
#include "firmware/control/environments.hpp"
#include "firmware/control/exo.hpp"
#include "firmware/control/filters.hpp"
#include "firmware/control/passivity.hpp"
#include "firmware/rig/exo_geometry.hpp"

using namespace exo::control;
using exo::q16_16;
using Q = q16_16;

namespace {

double q(double v) { return Q(v).to_double(); }
double d(Q v) { return v.to_double(); }

struct Rand {
  std::mt19937 rng{12345};
  double operator()(double lo, double hi) { return q(std::uniform_real_distribution<double>(lo, hi)(rng)); }
};

void report(const char* law, double worst, double bound, const char* unit) {
  std::printf("%-22s max |fixed - double| = %.3e %s (bound %.1e)\n", law, worst, unit, bound);
  EXPECT_LE(worst, bound) << law;
  EXPECT_GT(worst, 0.0) << law << ": no error at all means the test compared double with double";
}

constexpr int kTrials = 5000;

}  // namespace

// Kinematics: about 12 sin/cos products of lengths <= 0.05 m; each term errs <= 0.05 * 2e-5 (the
// table) + 2^-17 (rounding) -> 12 * 8.6e-6 ~ 1e-4 m.
TEST(FixedVsDouble, ExoKinematics) {
  Rand r;
  const ExoGeometry& g = exo::rig::kExoGeometry;
  double worst = 0;
  for (int i = 0; i < kTrials; ++i) {
    const double t1 = r(-0.6, 1.6), t2 = r(-1.6, 0.2);
    const auto a = exo_forward<double>(g, t1, t2);
    const auto b = exo_forward<Q>(g, Q(t1), Q(t2));
    for (double e : {a.tip.x - d(b.tip.x), a.tip.y - d(b.tip.y), a.p2.x - d(b.p2.x), a.p2.y - d(b.p2.y),
                     a.p1.x - d(b.p1.x), a.p1.y - d(b.p1.y)})
      worst = std::max(worst, std::fabs(e));
  }
  report("exo_forward", worst, 1e-4, "m");
}

// Gravity torques up to ~0.3 N m (0.5 kg at P1, P2): the lengths err ~1e-4 m (above), times
// (m1 + m2) g ~ 5 N: 5e-4 N m; the products are rounded to 2^-17 each and the later ones are
// multiplied by g = 9.81: ~1e-4 N m each. Bound 1.5e-3 N m (0.5 % of full scale).
TEST(FixedVsDouble, ExoGravity) {
  Rand r;
  const ExoGeometry& g = exo::rig::kExoGeometry;
  double worst = 0;
  for (int i = 0; i < kTrials; ++i) {
    const double t1 = r(-0.6, 1.6), t2 = r(-1.6, 0.2);
    const auto a = exo_gravity<double>(g, t1, t2);
    const auto b = exo_gravity<Q>(g, Q(t1), Q(t2));
    worst = std::max({worst, std::fabs(a[0] - d(b[0])), std::fabs(a[1] - d(b[1]))});
  }
  report("exo_gravity", worst, 1.5e-3, "N m");
}

// Tustin low-pass (5 Hz, 1 kHz) on PSD errors in +-6 mm: each step rounds two products (2^-16);
// the recursion sums them with gain 1/(1-a) ~ 32 -> ~5e-4 m worst case; the rounded coefficient
// b (0.0155 +- 7.6e-6) changes the DC gain by 0.05 % (3e-6 m). Bound 5e-4 m.
TEST(FixedVsDouble, TustinLowpass) {
  Rand r;
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    TustinLowpass<double> a(5.0, 1e-3);
    TustinLowpass<Q> b(5.0, 1e-3);
    a.reset(0.0);
    b.reset(Q(0.0));
    double u = 0;
    for (int i = 0; i < 2000; ++i) {
      u = q(std::clamp(u + r(-5e-4, 5e-4), -0.006, 0.006));
      worst = std::max(worst, std::fabs(a.update(u) - d(b.update(Q(u)))));
    }
  }
  report("TustinLowpass", worst, 5e-4, "m");
}

// Velocity estimate: the backward difference is exact on the grid, times 1000 (exact); the
// low-pass then adds its recursion rounding (2^-16 * 32 ~ 5e-4 m/s) to velocities of +-0.5 m/s,
// plus the coefficient's 0.05 % of the velocity: bound 1e-3 m/s.
TEST(FixedVsDouble, FilteredDifferentiator) {
  Rand r;
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    FilteredDifferentiator<double> a(5.0, 1e-3);
    FilteredDifferentiator<Q> b(5.0, 1e-3);
    double x = 0, v = 0;
    for (int i = 0; i < 2000; ++i) {
      v = std::clamp(v + r(-0.02, 0.02), -0.5, 0.5);
      x = q(x + v * 1e-3);
      worst = std::max(worst, std::fabs(a.update(x) - d(b.update(Q(x)))));
    }
  }
  report("FilteredDifferentiator", worst, 1e-3, "m/s");
}

// Wall, button, clay: K p + B v with K <= 5000 N/m on the grid: two rounded products and a sum,
// 3 * 2^-17 ~ 2.3e-5 N; the button's ramp slope is a rounded quotient (+-7.6e-6 N/m) times
// depths <= 4 mm: negligible. Bound 5e-5 N.
TEST(FixedVsDouble, WallButtonClay) {
  Rand r;
  double worst_w = 0, worst_b = 0, worst_c = 0;
  for (int i = 0; i < kTrials; ++i) {
    const WallParams wp{r(-0.2, 0.2), Side::kBelow, r(100, 5000), r(0, 20)};
    const double x = r(wp.pos_m - 0.005, wp.pos_m + 0.001), v = r(-0.3, 0.3);
    worst_w = std::max(worst_w, std::fabs(Wall<double>(wp).force(x, v) - d(Wall<Q>(wp).force(Q(x), Q(v)))));
    ButtonParams bp;  // the profile's depths on the grid, so that both see the same thresholds
    bp.x2_m = q(bp.x2_m);
    bp.x3_m = q(bp.x3_m);
    bp.x4_m = q(bp.x4_m);
    bp.pos_m = wp.pos_m;
    bp.k_stiff_npm = wp.k_npm;
    bp.b_nspm = wp.b_nspm;
    Button<double> ba(bp);
    Button<Q> bb(bp);
    const double xb = r(wp.pos_m - 0.015, wp.pos_m + 0.001);
    worst_b = std::max(worst_b, std::fabs(ba.force(xb, v) - d(bb.force(Q(xb), Q(v)))));
    const ClayParams cp{wp.pos_m, Side::kBelow, wp.k_npm, wp.b_nspm, 9.0, 0.05, 0.2};
    Clay<double> ca(cp);
    Clay<Q> cb(cp);
    worst_c = std::max(worst_c, std::fabs(ca.force(x, v, 1e-3) - d(cb.force(Q(x), Q(v), 1e-3))));
  }
  report("Wall", worst_w, 5e-5, "N");
  report("Button", worst_b, 5e-5, "N");
  report("Clay", worst_c, 5e-5, "N");
}

// One RK4 step of the yo-yo from random states: the time step is applied as a Q32 FineGain (exact
// to 2^-32), so each of the ~20 products rounds by 2^-17: position and velocity within 2e-5; the
// finger force K (xf - xv) + B (vf - vv) with K <= 50 N/m multiplies those: 1e-3 N.
// (Over many steps q16_16's 15 um grid still makes the integration drift: docs/control.md.)
TEST(FixedVsDouble, YoyoStep) {
  Rand r;
  double wx = 0, wv = 0, wf = 0;
  for (int i = 0; i < kTrials; ++i) {
    const YoyoParams yp{r(0.05, 0.5), r(5, 50), r(0, 1), 0.0, 0.0};
    const double xv = r(-0.05, 0.05), vv = r(-0.5, 0.5), xf = r(-0.05, 0.05), vf = r(-0.3, 0.3);
    Yoyo<double> a(yp, 1e-3);
    Yoyo<Q> b(yp, 1e-3);
    a.set_state(xv, vv);
    b.set_state(Q(xv), Q(vv));
    const double fa = a.step(xf, vf);
    const double fb = d(b.step(Q(xf), Q(vf)));
    wx = std::max(wx, std::fabs(a.position() - d(b.position())));
    wv = std::max(wv, std::fabs(a.velocity() - d(b.velocity())));
    wf = std::max(wf, std::fabs(fa - fb));
  }
  report("Yoyo position", wx, 2e-5, "m");
  report("Yoyo velocity", wv, 2e-5, "m/s");
  report("Yoyo force", wf, 1e-3, "N");
}

// Virtual mass, 10 steps: 1/M rounds to 2^-17 (relative 1.5e-4 at 20 kg) on accelerations up to
// 45 m/s^2, plus the products' rounding: bound 1e-4 m/s on the velocity.
TEST(FixedVsDouble, VirtualMassStep) {
  Rand r;
  double worst = 0;
  for (int i = 0; i < kTrials; ++i) {
    const MassParams mp{r(2, 20), r(0, 10), -9.81, 0.5};
    VirtualMass<double> a(mp, 1e-3);
    VirtualMass<Q> b(mp, 1e-3);
    a.reset({0, 0, 0});
    b.reset({Q(0.0), Q(0.0), Q(0.0)});
    const std::array<double, 3> f{r(-40, 40), r(-40, 40), r(-40, 90)};
    for (int k = 0; k < 10; ++k) {
      a.step(f);
      b.step({Q(f[0]), Q(f[1]), Q(f[2])});
    }
    for (int j = 0; j < 3; ++j) worst = std::max(worst, std::fabs(a.velocity()[j] - d(b.velocity()[j])));
  }
  report("VirtualMass velocity", worst, 1e-4, "m/s");
}

// Coil command: one rounded product F / k (1/k rounded to +-7.6e-6 of 0.53) on |F| <= 9.4 N,
// then clamps (exact): bound 1e-4 A.
TEST(FixedVsDouble, CoilCommand) {
  Rand r;
  double worst = 0;
  CoilCommand<double> a;
  CoilCommand<Q> b;
  const CoilParams cp{1.88, 5.0, 9.4, 1e9, 1e-3};  // slew out of the way: one-step law
  a.configure(cp);
  b.configure(cp);
  for (int i = 0; i < kTrials; ++i) {
    a.reset();
    b.reset();
    const double f = r(-15, 15);
    worst = std::max(worst, std::fabs(a.update(f, true) - d(b.update(Q(f), true))));
  }
  report("CoilCommand", worst, 1e-4, "A");
}

// Tracking PD + gravity: dominated by kp (60 N m/m) times the low-pass's recursion error
// (5e-4 m, above): 3e-2 N m, 1.5 % of the 2 N m torque limit; plus kd (1.5) times the rate
// estimate's 1e-3 m/s and the gravity bound. Bound 3e-2 N m.
TEST(FixedVsDouble, ExoTracker) {
  Rand r;
  double worst = 0;
  ExoTrackingParams p;
  for (int trial = 0; trial < 50; ++trial) {
    ExoTracker<double> a;
    ExoTracker<Q> b;
    a.configure(p);
    b.configure(p);
    a.reset({0, 0}, {1.0, -0.3});
    b.reset({Q(0.0), Q(0.0)}, {Q(1.0), Q(-0.3)});
    double e0 = 0, e1 = 0, t0 = 1.0, t1 = -0.3;
    for (int i = 0; i < 200; ++i) {
      e0 = q(std::clamp(e0 + r(-2e-4, 2e-4), -0.006, 0.006));
      e1 = q(std::clamp(e1 + r(-2e-4, 2e-4), -0.006, 0.006));
      t0 = q(t0 + r(-1e-3, 1e-3));
      t1 = q(t1 + r(-1e-3, 1e-3));
      const auto ta = a.update(exo::rig::kExoGeometry, {e0, e1}, {t0, t1});
      const auto tb = b.update(exo::rig::kExoGeometry, {Q(e0), Q(e1)}, {Q(t0), Q(t1)});
      worst = std::max({worst, std::fabs(ta[0] - d(tb[0])), std::fabs(ta[1] - d(tb[1]))});
    }
  }
  report("ExoTracker", worst, 3e-2, "N m");
}

// Passivity guard: computed in double inside; q16_16 only rounds its output (2^-17 N) and the
// position inputs are on the grid in both: bound 1e-5 N.
TEST(FixedVsDouble, PassivityGuard) {
  Rand r;
  PassivityGuard<double> a;
  PassivityGuard<Q> b;
  a.configure(PassivityParams{});
  b.configure(PassivityParams{});
  double worst = 0, x = 0;
  for (int i = 0; i < kTrials; ++i) {
    const double f = r(-5, 5);
    x = q(x + r(-5e-4, 5e-4));
    worst = std::max(worst, std::fabs(a.update(f, x) - d(b.update(Q(f), Q(x)))));
  }
  report("PassivityGuard", worst, 1e-5, "N");
}
