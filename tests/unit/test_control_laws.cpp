// The control laws against analytic results.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "firmware/control/coil.hpp"
#include "firmware/control/environments.hpp"
#include "firmware/control/exo.hpp"
#include "firmware/control/filters.hpp"
#include "firmware/control/passivity.hpp"
#include "firmware/rig/exo_geometry.hpp"

using namespace exo::control;
constexpr double kPi = std::numbers::pi;

namespace {

// Steady-state gain of the filter for a sine at f_hz, by simulation (independent of the design
// formula): run 20 periods, measure the amplitude over the last 10.
double simulated_gain(double f_hz, double fc, double dt) {
  TustinLowpass<double> lp(fc, dt);
  lp.reset(0.0);
  const int n = static_cast<int>(20.0 / (f_hz * dt));
  double peak = 0.0;
  for (int i = 0; i < n; ++i) {
    const double y = lp.update(std::sin(2 * kPi * f_hz * i * dt));
    if (i > n / 2) peak = std::max(peak, std::fabs(y));
  }
  return peak;
}

}  // namespace

TEST(Tustin, MinusThreeDbAtFiveHz) {
  const double dt = 1e-3;
  // -3 dB frequency by bisection on the simulated gain.
  double lo = 1.0, hi = 20.0;
  for (int it = 0; it < 30; ++it) {
    const double mid = 0.5 * (lo + hi);
    (simulated_gain(mid, 5.0, dt) > 1.0 / std::sqrt(2.0) ? lo : hi) = mid;
  }
  std::printf("measured -3 dB frequency: %.5f Hz\n", lo);
  EXPECT_NEAR(lo, 5.0, 0.05);  // within 1 %
  EXPECT_NEAR(simulated_gain(0.2, 5.0, dt), 1.0, 0.01);
  EXPECT_LT(simulated_gain(50.0, 5.0, dt), 0.12);  // first order: about 5/50
}

TEST(Tustin, DifferentiatorFollowsARamp) {
  FilteredDifferentiator<double> d(5.0, 1e-3);
  double v = 0;
  for (int i = 0; i < 3000; ++i) v = d.update(0.02 * i * 1e-3);  // 0.02 m/s
  EXPECT_NEAR(v, 0.02, 1e-6);
  FilteredDifferentiator<double> raw(0.0, 1e-3);
  raw.update(0.0);
  EXPECT_DOUBLE_EQ(raw.update(1e-3), 1.0);  // plain backward difference
}

// Over a measured interval the difference is taken over it (times its reciprocal); formed once by
// the caller (SampleInterval, one division a tick for all the laws' differences) it gives the same
// bits; none measured (0): the configured period.
TEST(Tustin, DifferentiatorOverAMeasuredInterval) {
  FilteredDifferentiator<double> by_dt(0.0, 1e-3), by_interval(0.0, 1e-3);
  double x = 0.0;
  by_dt.update(x);
  by_interval.update(x);
  for (const double dt : {2e-3, 0.37e-3, 1e-3, 0.0, 7.3e-3}) {
    const double prev = x;
    x += 1.7e-4;
    const double v = by_dt.update(x, dt);
    EXPECT_EQ(v, (x - prev) * (dt > 0.0 ? 1.0 / dt : 1.0 / 1e-3)) << dt;
    EXPECT_EQ(by_interval.update(x, exo::control::SampleInterval::of(dt)), v) << dt;
  }
}

// Gravity compensation balances the statics of the virtual-link model (Fig. 2-9): a point mass m1
// at distance d1 along theta1, and m2 at d2 along theta1 + theta2 beyond it. The generalised
// gravity force is the gradient of the potential energy, taken here numerically with d1, d2
// frozen at the configuration (as the model defines them).
TEST(Exo, GravityCompensationBalancesStatics) {
  const ExoGeometry& g = exo::rig::kExoGeometry;
  for (double th1 = -30.0; th1 <= 90.0; th1 += 15.0) {
    for (double th2 = -90.0; th2 <= 10.0; th2 += 10.0) {
      const double t1 = th1 * kPi / 180, t2 = th2 * kPi / 180;
      const auto p = exo_forward<double>(g, t1, t2);
      const double d1 = std::hypot(p.p1.x, p.p1.y);
      const double d2 = std::hypot(p.p2.x - p.p1.x, p.p2.y - p.p1.y);
      const double m1 = g.p1_mass_fraction * g.link1_mass_kg, m2 = g.p2_mass_fraction * g.link2_mass_kg;
      auto potential = [&](double a1, double a2) {
        const double y1 = d1 * std::sin(a1);
        const double y2 = y1 + d2 * std::sin(a1 + a2);
        return g.gravity_mps2 * (m1 * y1 + m2 * y2);
      };
      const double h = 1e-6;
      const double q1 = (potential(t1 + h, t2) - potential(t1 - h, t2)) / (2 * h);
      const double q2 = (potential(t1, t2 + h) - potential(t1, t2 - h)) / (2 * h);
      const auto comp = exo_gravity<double>(g, t1, t2);
      // Motor torque + gravity torque = 0 in every configuration.
      EXPECT_NEAR(comp[0] - q1, 0.0, 1e-7) << th1 << " " << th2;
      EXPECT_NEAR(comp[1] - q2, 0.0, 1e-7) << th1 << " " << th2;
    }
  }
  // Nonzero where the links are horizontal, zero where the distal one is vertical.
  EXPECT_GT(exo_gravity<double>(g, 0.0, 0.0)[0], 0.01);
  EXPECT_NEAR(exo_gravity<double>(g, kPi / 2, 0.0)[1], 0.0, 1e-12);
}

TEST(Exo, KinematicsHomeAndThetaThree) {
  const ExoGeometry& g = exo::rig::kExoGeometry;
  // theta2 = 0: the three links are collinear at theta1 (theta3 = 1.5 theta2 = 0).
  const auto p = exo_forward<double>(g, kPi / 3, 0.0);
  const double len = g.b_m + g.f_m + g.k_m;
  EXPECT_NEAR(p.tip.x, len * std::cos(kPi / 3), 1e-12);
  EXPECT_NEAR(p.tip.y, g.a_m - g.d_m + len * std::sin(kPi / 3), 1e-12);
  // Distal flexion rotates the last link by 1.5 theta2.
  const auto q = exo_forward<double>(g, 0.0, -kPi / 6);
  EXPECT_NEAR(q.tip.y, g.a_m - g.d_m + g.f_m * std::sin(-kPi / 6) + g.k_m * std::sin(-kPi / 4), 1e-12);
}

TEST(Exo, TrackerDrivesErrorDownAndClampsAsAVector) {
  ExoTrackingParams p;
  p.gravity_compensation = false;
  p.torque_limit_nm = {0.1, 0.1};
  ExoTracker<double> t;
  t.configure(p);
  t.reset({0.0, 0.0}, {0.0, 0.0});
  std::array<double, 2> tau{};
  for (int i = 0; i < 200; ++i) tau = t.update(exo::rig::kExoGeometry, {0.004, 0.001}, {0.0, 0.0});
  // Positive error -> positive torque; the clamp scales both so the ratio of the P terms survives.
  EXPECT_NEAR(tau[0], 0.1, 1e-9);
  EXPECT_NEAR(tau[1] / tau[0], (40.0 * 0.001) / (80.0 * 0.004), 1e-3);
}

TEST(Finger, EquationFiveOne) { EXPECT_DOUBLE_EQ(finger_position(-0.2, 0.08, 0.002), -0.118); }

TEST(Wall, ForcePenetrationSlope) {
  Wall<double> w(WallParams{-0.10, Side::kBelow, 2333.0, 0.0});
  EXPECT_DOUBLE_EQ(w.force(-0.09, 0.0), 0.0);  // above the surface
  for (double pen = 0.0005; pen < 0.004; pen += 0.0005) {
    EXPECT_NEAR(w.force(-0.10 - pen, 0.0), 2333.0 * pen, 1e-9);
  }
  // 7 N at 3 mm (Fig. 5-6: 7 N / 0.3 cm = 2333 N/m).
  EXPECT_NEAR(w.force(-0.103, 0.0), 7.0, 2e-3);
  // Damping acts on the penetration rate but never pulls.
  Wall<double> wd(WallParams{0.0, Side::kBelow, 1000.0, 10.0});
  EXPECT_NEAR(wd.force(-0.001, -0.05), 1.0 + 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(wd.force(-0.001, 0.5), 0.0);
  // A wall on the other side pushes the other way.
  Wall<double> up(WallParams{0.0, Side::kAbove, 1000.0, 0.0});
  EXPECT_NEAR(up.force(0.002, 0.0), -2.0, 1e-12);
}

TEST(Button, ProfilePointsAndHysteresis) {
  ButtonParams bp;  // defaults: 0.5 N, 3 N at 4 mm, to 10 mm, drop to 0.5 N, stiff from 12 mm
  bp.pos_m = 0.0;
  Button<double> b(bp);
  auto push = [&](double d) { return b.force(-d, 0.0); };
  EXPECT_DOUBLE_EQ(push(-0.001), 0.0);
  EXPECT_NEAR(push(1e-9), 0.5, 1e-6);           // initial load at contact
  EXPECT_NEAR(push(0.002), 0.5 + 2.5 * 0.5, 1e-9);  // halfway up the ramp
  EXPECT_NEAR(push(0.004), 3.0, 1e-9);          // detent at x2
  EXPECT_NEAR(push(0.0099), 3.0, 1e-9);         // held to x3
  EXPECT_FALSE(b.clicked());
  EXPECT_NEAR(push(0.0101), 0.5, 1e-9);         // the drop: click
  EXPECT_TRUE(b.clicked());
  EXPECT_EQ(b.clicks(), 1u);
  EXPECT_NEAR(push(0.013), 0.5 + 2000.0 * 0.001, 1e-9);  // stiff from x4
  // Release: no drop in the middle of the stroke (the detent force does not come back) ...
  EXPECT_NEAR(push(0.0099), 0.5, 1e-9);
  EXPECT_NEAR(push(0.005), 0.5, 1e-9);
  // ... until the finger is back on the ramp below x2, where the force jumps up.
  EXPECT_NEAR(push(0.0039), 0.5 + 625.0 * 0.0039, 1e-9);
  EXPECT_FALSE(b.clicked());
  // A second push clicks again.
  push(0.011);
  EXPECT_EQ(b.clicks(), 2u);
}

// Yo-yo with the finger held still: free damped oscillation, omega_d = sqrt(K/M - (B/2M)^2),
// envelope exp(-B t / 2M). Measured from zero crossings and peaks of the RK4 solution.
TEST(Yoyo, FreeOscillationFrequencyAndDecay) {
  const YoyoParams yp{0.2, 10.0, 0.1, 0.0, 0.0};
  Yoyo<double> y(yp, 1e-3);
  y.set_state(0.01, 0.0);
  const double dt = 1e-3;
  std::vector<double> crossings, peaks, peak_t;
  double prev = y.position(), prev2 = prev;
  for (int i = 1; i < 20000; ++i) {
    y.step(0.0, 0.0);
    const double x = y.position();
    if ((prev < 0) != (x < 0)) crossings.push_back((i - 1 + prev / (prev - x)) * dt);
    if (prev > prev2 && prev > x && prev > 0) {
      peaks.push_back(prev);
      peak_t.push_back((i - 1) * dt);
    }
    prev2 = prev;
    prev = x;
  }
  ASSERT_GE(crossings.size(), 10u);
  ASSERT_GE(peaks.size(), 5u);
  const double wd = std::sqrt(10.0 / 0.2 - std::pow(0.1 / 0.4, 2));
  const double period = 2 * (crossings.back() - crossings.front()) / (crossings.size() - 1);
  EXPECT_NEAR(period, 2 * kPi / wd, 0.01 * 2 * kPi / wd);
  const double sigma = std::log(peaks.front() / peaks.back()) / (peak_t.back() - peak_t.front());
  EXPECT_NEAR(sigma, 0.1 / 0.4, 0.01 * 0.1 / 0.4);
  // The finger feels the coupling's reaction: at rest displaced below the finger, pulled down.
  Yoyo<double> z(yp, 1e-3);
  z.set_state(-0.01, 0.0);
  EXPECT_NEAR(z.finger_force(0.0, 0.0), -0.1, 1e-12);
}

TEST(Yoyo, RestsUnderGravityWithStaticSag) {
  Yoyo<double> y(YoyoParams{0.1, 20.0, 0.5, 0.0, -9.81}, 1e-3);
  y.reset(0.0);
  EXPECT_NEAR(y.position(), -0.1 * 9.81 / 20.0, 1e-12);
  for (int i = 0; i < 1000; ++i) y.step(0.0, 0.0);
  EXPECT_NEAR(y.position(), -0.1 * 9.81 / 20.0, 1e-9);
  EXPECT_NEAR(y.finger_force(0.0, 0.0), -0.981, 1e-6);  // the finger carries the weight
}

TEST(VirtualMass, AcceleratesAndLimitsSpeedPreservingDirection) {
  VirtualMass<double> m(MassParams{5.0, 0.0, 0.0, 0.5}, 1e-3);
  m.reset({0, 0, 0});
  m.step({10.0, 0, 0});
  EXPECT_NEAR(m.acceleration()[0], 2.0, 1e-12);  // eq. 3.6
  for (int i = 0; i < 5000; ++i) m.step({30.0, 40.0, 0.0});
  const auto v = m.velocity();
  EXPECT_NEAR(std::hypot(v[0], v[1]), 0.5, 1e-9);
  EXPECT_NEAR(v[1] / v[0], 4.0 / 3.0, 1e-6);
  VirtualMass<double> g(MassParams{5.0, 0.0, -9.81, 0.5}, 1e-3);
  g.reset({0, 0, 0});
  g.step({0, 0, 49.05});  // the hand carries the weight (Fig. 3-12: about 49 N)
  EXPECT_NEAR(g.acceleration()[2], 0.0, 1e-12);
}

TEST(Clay, ElasticBelowYieldPlasticAboveAndFades) {
  ClayParams cp{0.0, Side::kBelow, 1000.0, 0.0, 3.0, 0.05, 0.2};
  Clay<double> c(cp);
  EXPECT_NEAR(c.force(-0.002, 0.0, 1e-3), 2.0, 1e-12);  // elastic
  EXPECT_DOUBLE_EQ(c.surface(), 0.0);
  EXPECT_NEAR(c.force(-0.005, 0.0, 1e-3), 3.0, 1e-12);  // at yield: the surface gives way
  EXPECT_NEAR(c.surface(), -0.002, 1e-12);
  EXPECT_DOUBLE_EQ(c.force(-0.001, 0.0, 1e-3), 0.0);    // released: no spring back (plastic)
  // Streamed surface: fresh, then held, then faded linearly.
  c.set_surface(-0.001);
  EXPECT_NEAR(c.force(-0.002, 0.0, 1e-3), 1.0, 1e-12);
  double f = 0;
  for (int i = 0; i < 49; ++i) f = c.force(-0.002, 0.0, 1e-3);
  EXPECT_NEAR(f, 1.0, 1e-12);  // 50 ms: still held
  for (int i = 0; i < 100; ++i) f = c.force(-0.002, 0.0, 1e-3);
  EXPECT_TRUE(c.stale());
  EXPECT_NEAR(f, 0.5, 1e-9);  // halfway through the 0.2 s fade
  for (int i = 0; i < 200; ++i) f = c.force(-0.002, 0.0, 1e-3);
  EXPECT_DOUBLE_EQ(f, 0.0);
}

TEST(Coil, ClampsSlewAndField) {
  CoilCommand<double> c;
  c.configure(CoilParams{1.88, 5.0, 9.4, 2000.0, 1e-3});
  c.reset();
  EXPECT_NEAR(c.update(1.88, true), 1.0, 1e-12);   // F = k i
  EXPECT_NEAR(c.update(-100.0, true), -1.0, 1e-12);  // slew: 2 A per tick
  double i = 0;
  for (int k = 0; k < 10; ++k) i = c.update(-100.0, true);
  EXPECT_NEAR(i, -5.0, 1e-12);                       // 9.4 N / 1.88 = 5 A, sign kept
  EXPECT_TRUE(c.clamped());
  EXPECT_LE(std::fabs(c.force()), 9.41);
  EXPECT_DOUBLE_EQ(c.update(5.0, false), 0.0);       // out of the field: off at once
}

TEST(Coil, I2tTripsAfterTwoSecondsAtFiveAmps) {
  CoilThermal t;
  int ticks = 0;
  while (t.update(5.0, 1e-3) && ticks < 10000) ++ticks;
  EXPECT_NEAR(ticks, 2000, 2);
  CoilThermal cool;
  for (int k = 0; k < 100000; ++k) ASSERT_TRUE(cool.update(2.0, 1e-3));  // continuous rating
}

TEST(Coupling, EquationFourTwentyThree) {
  EXPECT_DOUBLE_EQ(coupling_force(1000.0, 10.0, 0.01, 0.0, 0.1, 0.0), 10.0 + 1.0);
}

// Free space stays free: with a deficit on the books, a tick where the scene renders no force
// gets no damping (no drag on the free finger); the next contact does.
TEST(Passivity, NoDampingWhereTheSceneRendersNoForce) {
  PassivityGuard<double> g;
  g.configure(PassivityParams{});
  double x = 0.0;
  g.update(0.5, x);
  for (int i = 0; i < 20; ++i) g.update(0.5, x += 1e-4);  // an active law: a deficit of 20 x 0.05 mJ
  ASSERT_LT(g.energy_j(), 0.0);
  EXPECT_EQ(g.update(0.0, x += 1e-4), 0.0);  // out of contact, moving at 0.1 m/s: nothing added
  EXPECT_EQ(g.damping_nspm(), 0.0);
  EXPECT_LT(g.energy_j(), 0.0);  // the deficit waits for the next contact
  EXPECT_LT(g.update(0.5, x += 1e-4), 0.5);  // back in contact with the deficit: damped
  EXPECT_GT(g.damping_nspm(), 0.0);
}

// The dead band: a deficit within it (the observer's noise) is left alone; beyond it the
// controller dissipates only the excess, alpha v^2 T = -(E + deadband).
TEST(Passivity, DeadBandLeavesTheObserversNoiseAlone) {
  PassivityGuard<double> g;
  PassivityParams p{};
  p.deadband_j = 1e-4;
  g.configure(p);
  double x = 0.0;
  g.update(0.5, x);
  int n = 0;
  for (; n < 100 && g.damping_nspm() == 0.0; ++n) g.update(0.5, x += 1e-4);  // 0.05 mJ per step
  // Two steps into the band (the first pairs the priming force), then the third crosses it.
  EXPECT_EQ(n, 3);
  EXPECT_LT(g.energy_j(), -1e-4);
  EXPECT_NEAR(g.damping_nspm() * 0.1 * 0.1 * 1e-3, -(g.energy_j() + 1e-4), 1e-15);
}

TEST(Passivity, ObserverAndController) {
  PassivityGuard<double> g;
  g.configure(PassivityParams{1e-3, 40.0, 0.05, 1e-3, true, 0.0});  // the plain controller: no dead band
  // The finger moves at 0.1 m/s. A dissipative law (f = -5 v) accumulates the energy
  // sum(5 v * v T) and is left alone.
  double x = 0.0;
  g.update(-0.5, x);
  for (int i = 0; i < 100; ++i) {
    x += 1e-4;
    EXPECT_DOUBLE_EQ(g.update(-0.5, x), -0.5);
  }
  EXPECT_NEAR(g.energy_j(), 100 * 0.5 * 1e-4, 1e-12);
  // An active law (f = +5 v) drains it; once negative, the controller adds damping.
  double f = 0;
  int n = 0;
  while (g.damping_nspm() == 0.0 && n < 1000) {
    x += 1e-4;
    f = g.update(0.5, x);
    ++n;
  }
  // 5e-3 J banked; the first active step still carries the last dissipative force (ZOH pairing),
  // then 0.05 mJ per step: negative after 1 + 101 + 1 steps.
  EXPECT_NEAR(n, 103, 1);
  EXPECT_GT(g.damping_nspm(), 0.0);
  EXPECT_NEAR(f, 0.5 - g.damping_nspm() * 0.1, 1e-12);
  // The damping just cancels the deficit: alpha v^2 T = -E.
  EXPECT_NEAR(g.damping_nspm() * 0.1 * 0.1 * 1e-3, -g.energy_j(), 1e-12);
  // The controlled force, applied over the next step, removes that deficit: what remains is the
  // active law's work of that one step, -0.5 N * 0.1 mm.
  x += 1e-4;
  g.update(0.5, x);
  EXPECT_NEAR(g.energy_j(), -0.5 * 1e-4, 1e-12);
  EXPECT_FALSE(g.tripped());
  // Beyond the damping cap the deficit grows and the guard trips.
  for (int i = 0; i < 100000 && !g.tripped(); ++i) {
    x += 1e-3;
    g.update(100.0, x);
  }
  EXPECT_TRUE(g.tripped());
}
