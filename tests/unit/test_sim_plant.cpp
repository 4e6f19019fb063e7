// The sim board's plant against analytic solutions and independent implementations.
#include <gtest/gtest.h>

// The plant is part of the sim board only; with another board this file tests nothing.
#if __has_include("plant/plant.hpp")
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "boards/sim/plant/plant.hpp"
#include "boards/sim/plant/sincos.hpp"
#include "firmware/control/puma_rne.hpp"
#include "firmware/core/rounding.hpp"
#include "firmware/rig/rig.hpp"

namespace {
using namespace exo::sim;
constexpr double kPi = 3.14159265358979323846;
struct Vec2p {
  double x, y;
};

// sin_turns against the long-double library (the angle 2 pi x formed in long double, so the
// reference carries no rounding of its own at this level): within 3e-16 (1.35 ulp of 1.0, the
// largest values) at quarter, eighth and finer points over four turns either side (every quadrant:
// the sin and the cos polynomial), uniform draws in (0, 1], and beyond 2^48 turns (the library's
// own call). glibc's std::sin(2 pi x) in double is itself up to ~7e-16 off there (the rounding of
// 2 pi x).
TEST(SimTurns, SinOfTurnsMatchesTheLongDoubleLibraryWithin3e16) {
  const long double two_pi = 6.283185307179586476925286766559L;
  double worst = 0.0;
  const auto check = [&](double x) {
    const long double a = two_pi * static_cast<long double>(x);
    worst = std::max(worst, std::fabs(sin_turns(x) - static_cast<double>(std::sin(a))));
  };
  for (int i = -4096; i <= 4096; ++i) check(i / 1024.0);
  for (int i = -100000; i <= 100000; ++i) check(i * 4.0e-5 + 1e-7);
  Rng rng(7);
  for (int i = 0; i < 200000; ++i) check(rng.uniform());
  EXPECT_LE(worst, 3e-16);
  EXPECT_EQ(sin_turns(0.25), 1.0);
  EXPECT_EQ(sin_turns(-0.75), 1.0);
  EXPECT_EQ(sin_turns(0.5), 0.0);
  EXPECT_EQ(sin_turns(0x1p49), std::sin(6.283185307179586 * 0x1p49));  // the library's path
  EXPECT_TRUE(std::isnan(sin_turns(std::nan(""))));
}

TEST(SimSinCos, SinCosOfRadiansWithinAnUlpOfTheExactValue) {
  // The arm step's trig (sincos.hpp) against the long-double library, whose error is far below a
  // double's ulp: each value within 0.8 ulp of the exact one over +-20 rad (the joints and arcs
  // take a few radians), through all quadrants and at the quarter-turn edges.
  const auto ulp = [](double v) { return std::nextafter(std::fabs(v), INFINITY) - std::fabs(v); };
  double worst_ulp = 0.0;
  const auto check = [&](double x) {
    const SinCos t = sin_cos(x);
    const long double s = std::sin(static_cast<long double>(x)), c = std::cos(static_cast<long double>(x));
    worst_ulp = std::max({worst_ulp, static_cast<double>(std::fabs(t.sin - s)) / ulp(static_cast<double>(s)),
                          static_cast<double>(std::fabs(t.cos - c)) / ulp(static_cast<double>(c))});
  };
  for (int i = -200000; i <= 200000; ++i) check(i * 1.0000001e-4);
  for (int k = -12; k <= 12; ++k)
    for (int e = -3; e <= 3; ++e) check(k * (kPi / 4) + e * 4e-16 * (1 + std::abs(k)));
  EXPECT_LE(worst_ulp, 0.8);
  EXPECT_EQ(sin_cos(0.0).cos, 1.0);
  EXPECT_TRUE(std::signbit(sin_cos(-0.0).sin));
  EXPECT_EQ(sin_cos(3e6).sin, std::sin(3e6));  // the library's path
  EXPECT_TRUE(std::isnan(sin_cos(std::nan("")).sin));
}

TEST(SimSinCos, TwoAtOnceAreSinCosBitForBit) {
  // sin_cos2 (one vector, the quadrant by masks) gives each lane's sin_cos to the bit: every
  // quadrant and its edges, zeros of both signs, a lane on the library's path, NaN.
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  const auto same = [&](double x0, double x1) {
    SinCos a, b;
    sin_cos2(x0, x1, a, b);
    const SinCos ea = sin_cos(x0), eb = sin_cos(x1);
    return bits(a.sin) == bits(ea.sin) && bits(a.cos) == bits(ea.cos) && bits(b.sin) == bits(eb.sin) &&
           bits(b.cos) == bits(eb.cos);
  };
  int differ = 0;
  for (int i = -200000; i <= 200000; ++i) differ += !same(i * 1.0000001e-4, -i * 0.7e-4 + 0.3);
  for (int k = -12; k <= 12; ++k)
    for (int e = -3; e <= 3; ++e) differ += !same(k * (kPi / 4) + e * 4e-16 * (1 + std::abs(k)), -k * (kPi / 4));
  EXPECT_EQ(differ, 0);
  for (const double z : {0.0, -0.0}) {
    EXPECT_TRUE(same(z, 1.0));
    EXPECT_TRUE(same(-2.5, z));
  }
  EXPECT_TRUE(same(3e6, 0.5));
  EXPECT_TRUE(same(0.5, -3e6));
  SinCos a, b;
  sin_cos2(std::nan(""), 0.25, a, b);
  EXPECT_TRUE(std::isnan(a.sin) && std::isnan(a.cos));
  EXPECT_EQ(bits(b.sin), bits(sin_cos(0.25).sin));
}

// IntentScript remembers the segment of its last lookup (checked at every use): in any order of
// times (forward, backward, on the keys, keys sharing a time, a mode change, before and after the
// script, NaN) and after a key is added, value, force_mode and sample give what the definition gives: the first key before
// the first key, the last after the last, else the straight line between the keys around t (a
// step at a mode change) and the mode of the last key at or before t, found here by a plain search.
TEST(SimIntent, TheRememberedSegmentGivesTheDefinitionsValueAtAnyTime) {
  IntentScript<1> s;
  const double kt[] = {0.5, 1.0, 1.0, 2.0, 3.0, 3.0, 4.5};
  const double kv[] = {0.1, 0.3, -0.2, 0.4, 0.4, 1.5, 0.0};
  const bool km[] = {false, false, false, true, false, false, true};
  const std::size_t n = sizeof kt / sizeof kt[0];
  for (std::size_t i = 0; i < n; ++i) ASSERT_TRUE(s.add({kt[i], {kv[i]}, km[i]}));
  s.set_sine({0.01}, 2.0, 1.5);
  const auto want = [&](double t, bool& mode) {
    mode = km[0];
    for (std::size_t i = 0; i < n && kt[i] <= t; ++i) mode = km[i];
    double v = kv[n - 1];
    if (t <= kt[0]) {
      v = kv[0];
    } else {
      for (std::size_t i = 1; i < n; ++i)
        if (t < kt[i]) {
          v = km[i - 1] != km[i] ? kv[i - 1] : kv[i - 1] + (t - kt[i - 1]) / (kt[i] - kt[i - 1]) * (kv[i] - kv[i - 1]);
          break;
        }
    }
    if (t >= 1.5) v += 0.01 * std::sin(2 * kPi * 2.0 * (t - 1.5));
    return v;
  };
  std::vector<double> times;
  for (double t = -0.25; t < 5.0; t += 0.125) times.push_back(t);       // forward
  for (double t = 5.0; t > -0.5; t -= 0.3) times.push_back(t);          // backward
  for (double t : kt) times.insert(times.end(), {t, 5.0, t, 0.0, t});   // on the keys, jumping
  times.push_back(std::nan(""));
  for (double t : times) {
    bool mode = false;
    const double v = want(t, mode);
    const auto smp = s.sample(t);
    if (std::isnan(t)) {
      EXPECT_TRUE(std::isnan(s.value(t)[0]) || s.value(t)[0] == kv[n - 1]);
      EXPECT_EQ(s.force_mode(t), km[0]);
      continue;
    }
    EXPECT_NEAR(s.value(t)[0], v, 1e-15) << "t=" << t;
    EXPECT_EQ(s.force_mode(t), mode) << "t=" << t;
    EXPECT_EQ(smp.value[0], s.value(t)[0]) << "t=" << t;
    EXPECT_EQ(smp.force_mode, mode) << "t=" << t;
  }
  // A key added after a lookup: the segment after the old last key is one between keys now.
  const double sine6 = 0.01 * std::sin(2 * kPi * 2.0 * (6.0 - 1.5));
  EXPECT_NEAR(s.value(6.0)[0], kv[n - 1] + sine6, 1e-15);
  ASSERT_TRUE(s.add({7.0, {1.0}, true}));
  EXPECT_NEAR(s.sample(6.0).value[0], kv[n - 1] + (6.0 - 4.5) / 2.5 * (1.0 - kv[n - 1]) + sine6, 1e-15);
  s.clear();
  EXPECT_NEAR(s.value(2.0)[0], 0.01 * std::sin(2 * kPi * 2.0 * 0.5), 1e-17);
  EXPECT_FALSE(s.force_mode(2.0));
  ASSERT_TRUE(s.add({1.0, {2.0}, true}));
  EXPECT_NEAR(s.sample(2.0).value[0], 2.0 + 0.01 * std::sin(2 * kPi * 2.0 * 0.5), 1e-15);
  EXPECT_TRUE(s.sample(2.0).force_mode);
}

TEST(SimFinger, ForceStepOfTheMassDamperMatchesTheAnalyticResponse) {
  // m x'' = F - B x' from rest: v = F/B (1 - e^{-t/T}), x = F/B (t - T (1 - e^{-t/T})), T = m/B.
  Finger f;
  f.p.stiffness_npm = 0.0;
  f.p.range_m = 10.0;
  const double F = 0.5, m = f.p.mass_kg, B = f.p.damping_nspm, T = m / B;
  const double dt = 1e-4;
  for (int k = 1; k <= 1000; ++k) {
    f.step(dt, 0.0, F, /*force_mode=*/true);
    if (k % 100 == 0) {
      const double t = k * dt;
      const double v = F / B * (1 - std::exp(-t / T));
      const double x = F / B * (t - T * (1 - std::exp(-t / T)));
      EXPECT_NEAR(f.s.vel_mps, v, 1e-9 * F / B) << "t=" << t;
      EXPECT_NEAR(f.s.pos_m, x, 1e-9 * F / B) << "t=" << t;
    }
  }
  EXPECT_NEAR(f.s.vel_mps, F / B * (1 - std::exp(-0.1 / T)), 1e-9);
}

// Keys sharing the first key's time: at that time (and before) the value is the first key's, the
// mode at that time the last one's; just after it the line from the last of them. The remembered segment of a
// later time (sample's inline path) must not answer for the first key's time.
TEST(SimIntent, KeysSharingTheFirstTimeGiveTheFirstKeyThenTheLastKeysLine) {
  IntentScript<1> s;
  ASSERT_TRUE(s.add({0.5, {0.1}, false}));
  ASSERT_TRUE(s.add({0.5, {0.7}, true}));
  ASSERT_TRUE(s.add({1.5, {0.2}, true}));
  const double just_after = std::nextafter(0.5, 1.0);
  for (double t : {0.75, 0.5, 0.75, just_after, 0.5, 0.25, just_after}) {
    const auto smp = s.sample(t);
    const double want = t <= 0.5 ? 0.1 : 0.7 + (t - 0.5) / 1.0 * (0.2 - 0.7);
    EXPECT_EQ(smp.value[0], want) << "t=" << t;
    EXPECT_EQ(smp.force_mode, t >= 0.5) << "t=" << t;  // before the first key: the first key's
    EXPECT_EQ(s.value(t)[0], want) << "t=" << t;
  }
}

// A Run over [t0, t1] (the plant's span of one call's steps): where run() says the remembered
// segment holds the span (whole), at(run, t) is sample(t) bit for bit at every t of it, for spans
// within lines, on held segments, across a key (not whole), before, across and after the sine's
// start. Every change of a script gives it a new stamp; a copy keeps the original's.
TEST(SimIntent, ARunGivesSampleBitForBitAndAChangeANewStamp) {
  IntentScript<1> s;
  ASSERT_TRUE(s.add({0.5, {0.1}, false}));
  ASSERT_TRUE(s.add({1.0, {0.3}, false}));
  ASSERT_TRUE(s.add({2.0, {0.4}, true}));  // a mode change: held to 3.0
  ASSERT_TRUE(s.add({3.0, {-0.2}, true}));
  s.set_sine({0.01}, 2.0, 1.25);
  const double dt = 1e-4;
  int whole = 0, sine_whole = 0, split = 0;
  for (std::int64_t k0 = 0; k0 < 40000; k0 += 37) {
    const std::int64_t n = 1 + k0 % 23;
    const double t0 = static_cast<double>(k0 + 1) * dt, t1 = static_cast<double>(k0 + n) * dt;
    (void)s.sample(t0);  // the segment of t0 remembered, as the plant's previous step leaves it
    const auto r = s.run(t0, t1);
    if (!r.whole) {
      ++split;
      continue;
    }
    ++whole;
    sine_whole += r.sine;
    for (std::int64_t k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k0 + k) * dt;
      const auto a = s.at(r, t);
      const auto b = s.sample(t);
      ASSERT_EQ(std::bit_cast<std::uint64_t>(a.value[0]), std::bit_cast<std::uint64_t>(b.value[0])) << "t=" << t;
      ASSERT_EQ(a.force_mode, b.force_mode) << "t=" << t;
    }
  }
  EXPECT_GT(whole, 900);
  EXPECT_GT(sine_whole, 600);
  EXPECT_GT(split, 0);
  const std::uint64_t st = s.stamp();
  const IntentScript<1> copy = s;
  EXPECT_EQ(copy.stamp(), st);
  s.set_sine({0.01}, 2.0, 1.25);
  const std::uint64_t st2 = s.stamp();
  EXPECT_NE(st2, st);
  ASSERT_TRUE(s.add({4.0, {0.0}, false}));
  EXPECT_NE(s.stamp(), st2);
  IntentScript<1> other;
  ASSERT_TRUE(other.add({0.5, {0.1}, false}));
  EXPECT_NE(other.stamp(), s.stamp());
  other.clear();
  EXPECT_NE(other.stamp(), s.stamp());
}

TEST(SimFinger, PositionIntentStepSettlesLikeTheSecondOrderSystem) {
  // Underdamped mass-spring-damper toward a 10 mm step: x = X (1 - e^{-zw t}(cos wd t + zw/wd sin wd t)).
  Finger f;
  const double X = 0.01, m = f.p.mass_kg, K = f.p.stiffness_npm, B = f.p.damping_nspm;
  const double wn = std::sqrt(K / m), z = B / (2 * std::sqrt(K * m)), wd = wn * std::sqrt(1 - z * z);
  ASSERT_LT(z, 1.0);
  for (int k = 1; k <= 2000; ++k) {
    f.step(1e-4, 0.0, X, false);
    const double t = k * 1e-4;
    const double x = X * (1 - std::exp(-z * wn * t) * (std::cos(wd * t) + z * wn / wd * std::sin(wd * t)));
    if (k % 250 == 0) {
      EXPECT_NEAR(f.s.pos_m, x, 1e-9) << "t=" << t;
    }
  }
}

TEST(SimCoil, ForceAtTheCurrentLimitIsTheDissertations9_41N) {
  Coil c;
  for (int k = 0; k < 200; ++k) c.step(1e-4, 7.0);  // above the limit: clamped to 5 A
  EXPECT_NEAR(c.s.current_a, 5.0, 1e-9);
  const double f = c.force_n(0.0);
  EXPECT_NEAR(f, 9.41, 0.005 * 9.41);  // eq. 2.1, within 0.5 %
  EXPECT_NEAR(f, exo::rig::kCoilNPerA * 5.0, 1e-9);
}

TEST(SimCoil, CurrentFollowsTheLROverRTimeConstant) {
  Coil c;
  const double tau = c.p.inductance_h / c.p.resistance_ohm;
  const double dt = tau / 20;
  for (int k = 0; k < 20; ++k) c.step(dt, 2.0);
  EXPECT_NEAR(c.s.current_a, 2.0 * (1 - std::exp(-1.0)), 1e-9);
}

TEST(SimCoil, ForceFadesWhenTheCoilLeavesTheField) {
  Coil c;
  for (int k = 0; k < 100; ++k) c.step(1e-4, 1.0);
  EXPECT_DOUBLE_EQ(c.force_n(c.p.field_halfwidth_m), c.force_n(0));
  EXPECT_NEAR(c.force_n(c.p.field_halfwidth_m + 0.5 * c.p.field_falloff_m), 0.5 * c.force_n(0), 1e-12);
  EXPECT_EQ(c.force_n(-(c.p.field_halfwidth_m + c.p.field_falloff_m + 1e-3)), 0.0);
}

TEST(SimCoil, HeatingIntegratesI2tAndWarmsTheCoil) {
  Coil c;
  for (int k = 0; k < 10000; ++k) c.step(1e-4, 5.0);  // 1 s
  EXPECT_NEAR(c.s.i2t_a2s, 25.0, 0.01);               // the lag costs ~tau * 25 A^2
  // Heat 25 * R J over 1 s into C: dT ~ 25 R / C (cooling is negligible over 1 s).
  EXPECT_NEAR(c.s.temp_c - c.p.ambient_c, 25.0 * c.p.resistance_ohm / c.p.thermal_capacity_j_per_k, 0.05);
}

TEST(SimPsd, LinearInsideTheSensorAndAtTheRailOutside) {
  Psd psd;
  psd.p.noise_v_rms = 0.0;
  Rng rng(1);
  EXPECT_NEAR(psd.volts(1e-3, rng) * exo::rig::kPsdMetresPerVolt[0], 1e-3, 1e-12);
  EXPECT_NEAR(psd.volts(-2e-3, rng) * exo::rig::kPsdMetresPerVolt[0], -2e-3, 1e-12);
  EXPECT_EQ(psd.volts(8e-3, rng), psd.p.rail_v);
  EXPECT_EQ(psd.volts(-8e-3, rng), -psd.p.rail_v);
  psd.forced_saturation = true;
  EXPECT_EQ(psd.volts(0.0, rng), psd.p.rail_v);
}

TEST(SimRng, SameSeedSameSequenceAndUnitVariance) {
  Rng a(7), b(7), c(8);
  double s = 0, s2 = 0;
  bool differs = false;
  for (int i = 0; i < 20000; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    if (x != c.normal()) differs = true;
    s += x;
    s2 += x * x;
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(s / 20000, 0.0, 0.03);
  EXPECT_NEAR(s2 / 20000, 1.0, 0.04);
}

// The ziggurat's tables (rng.hpp) against their definition: the strips' common area v is r f(r)
// plus the tail's area sqrt(pi / 2) erfc(r / sqrt 2); every strip i >= 1, x_i (f(x_(i+1)) - f(x_i)),
// has that area, the top one (up to f(0) = 1) too, which is what r is chosen for.
TEST(SimRng, ZigguratStripsHaveOneAreaAndCloseAtTheTop) {
  namespace z = exo::sim::zig;
  const auto& t = z::kTables;
  const double f_r = std::exp(-0.5 * z::kR * z::kR);
  EXPECT_NEAR(z::kR * f_r + std::sqrt(kPi / 2) * std::erfc(z::kR / std::sqrt(2.0)), z::kV, 1e-17);
  EXPECT_EQ(t.x[1], z::kR);
  EXPECT_NEAR(t.x[0] * t.fx[0], z::kV, 1e-18);
  for (int i = 1; i < z::kLayers; ++i) {
    const double next_f = i + 1 < z::kLayers ? std::exp(-0.5 * t.x[i + 1] * t.x[i + 1]) : 1.0;
    EXPECT_NEAR(t.x[i] * (next_f - t.fx[i]), z::kV, 1e-15) << "strip " << i;
    EXPECT_LT(t.x[i + 1], t.x[i]);
    EXPECT_EQ(t.ratio[i], t.x[i + 1] / t.x[i]);
  }
  EXPECT_EQ(t.x[z::kLayers], 0.0);
  EXPECT_EQ(t.fx[z::kLayers], 1.0);
}

// Rng::normal's distribution against the standard normal's: the empirical CDF of 10^6 draws
// within 0.0016 of Phi(x) = erfc(-x / sqrt 2) / 2 at 81 points over +-4 (Kolmogorov-Smirnov's
// 1 % bound for 10^6 draws: 1.63 / sqrt(n)); the draws beyond the base strip's r (the tail's
// path), 2 (1 - Phi(r)) = 2.58e-4 of them, within 4 binomial sigmas; the fourth moment 3.
TEST(SimRng, NormalFollowsTheStandardNormalsDistribution) {
  Rng rng(12345);
  constexpr int kN = 1000000;
  constexpr int kPoints = 81;
  std::vector<int> below(kPoints, 0);
  int beyond_r = 0;
  double m4 = 0.0;
  for (int n = 0; n < kN; ++n) {
    const double x = rng.normal();
    ASSERT_TRUE(std::isfinite(x));
    for (int k = 0; k < kPoints; ++k)
      if (x <= -4.0 + 0.1 * k) ++below[static_cast<std::size_t>(k)];
    if (std::fabs(x) > exo::sim::zig::kR) ++beyond_r;
    m4 += x * x * x * x;
  }
  double worst = 0.0;
  for (int k = 0; k < kPoints; ++k) {
    const double x = -4.0 + 0.1 * k;
    const double phi = 0.5 * std::erfc(-x / std::sqrt(2.0));
    worst = std::max(worst, std::fabs(below[static_cast<std::size_t>(k)] / double(kN) - phi));
  }
  EXPECT_LT(worst, 1.63 / std::sqrt(double(kN)));
  const double p_tail = std::erfc(exo::sim::zig::kR / std::sqrt(2.0));
  EXPECT_NEAR(beyond_r, kN * p_tail, 4.0 * std::sqrt(kN * p_tail));
  EXPECT_NEAR(m4 / kN, 3.0, 0.05);  // its standard error: sqrt(96 / n) ~ 0.01
}

// ---- exoskeleton
// Eq. 2.2 / 2.3 written out independently here (P1, P2 of Figure 2-9) with the one geometry
// the plant and the firmware share (firmware/rig/exo_geometry.hpp).
Vec2p eq22_p1(const exo::control::ExoGeometry& g, double t1) {
  return {(g.b_m - g.c_m) * std::cos(t1) + g.e_m * std::cos(t1 - g.phi1_rad),
          g.a_m - g.d_m + (g.b_m - g.c_m) * std::sin(t1) + g.e_m * std::sin(t1 - g.phi1_rad)};
}
Vec2p eq23_p2(const exo::control::ExoGeometry& g, double t1, double t2) {
  const double t3 = 1.5 * t2, p1 = g.phi1_rad;
  return {g.b_m * std::cos(t1) + (g.f_m - g.g_m) * std::cos(t1 + t2) + g.h_m * std::sin(t1 - p1) +
              g.j_m * std::cos(t1 + t2 + g.phi2_rad) + (g.k_m - g.l_m) * std::cos(t1 + t3) + g.m_m * std::sin(t1 + t2 - p1) +
              g.l_m * std::cos(p1) * std::cos(t1 + t3 - p1),
          g.a_m - g.d_m + g.b_m * std::sin(t1) + (g.f_m - g.g_m) * std::sin(t1 + t2) - g.h_m * std::cos(t1 - p1) +
              g.j_m * std::sin(t1 + t2 + g.phi2_rad) + (g.k_m - g.l_m) * std::sin(t1 + t3) - g.m_m * std::cos(t1 + t2 - p1) +
              g.l_m * std::cos(p1) * std::sin(t1 + t3 - p1)};
}

TEST(SimExo, HomePoseAndExtensionsFollowTheKinematicModelOfSection223) {
  Plant plant;
  const auto& g = plant.exo.p.geom;
  EXPECT_EQ(g.b_m, exo::rig::kExoGeometry.b_m);  // the plant uses the shared geometry
  plant.exo.p.geom.gravity_mps2 = 0;
  plant.reset(1);
  // Home (Fig. 2-6: theta1 = 60 deg, theta2 = 0), proximal extension (Fig. 2-7a: -30 deg, 0) and
  // distal extension (Fig. 2-7b: 60 deg, -90 deg), set on the plant and read back through the
  // encoders and the rig's scale, then through the control side's forward kinematics.
  const double poses[3][2] = {{60, 0}, {-30, 0}, {60, -90}};
  const std::int64_t edges[3][2] = {{0, 0}, {-10000, 0}, {0, -10000}};  // 90 deg = 1/4 rev x gear 20 x 2000
  for (int k = 0; k < 3; ++k) {
    plant.exo.s.theta_rad = {poses[k][0] * kPi / 180, poses[k][1] * kPi / 180};
    double th[2];
    for (unsigned i = 0; i < 2; ++i) {
      EXPECT_EQ(plant.exo_encoder_edges(i), edges[k][i]) << "pose " << k;
      th[i] = exo::rig::kExoHomeRad[i] + static_cast<double>(plant.exo_encoder_edges(i)) * exo::rig::kExoRadPerCount[i];
      EXPECT_NEAR(th[i], poses[k][i] * kPi / 180, 1e-12);
    }
    const auto pts = exo::control::exo_forward<double>(g, th[0], th[1]);
    const Vec2p p1 = eq22_p1(g, th[0]), p2 = eq23_p2(g, th[0], th[1]);
    EXPECT_NEAR(pts.p1.x, p1.x, 1e-12);
    EXPECT_NEAR(pts.p1.y, p1.y, 1e-12);
    EXPECT_NEAR(pts.p2.x, p2.x, 1e-12);
    EXPECT_NEAR(pts.p2.y, p2.y, 1e-12);
  }
}

TEST(SimExo, GravityTermsAreEquations2_4And2_5) {
  // From rest with the motors unpowered, the first step's acceleration is -G / J per joint.
  Exo e;
  const auto& g = e.p.geom;
  const double t1 = 0.7, t2 = -0.4;
  e.s.theta_rad = {t1, t2};
  const Vec2p P1 = eq22_p1(g, t1), P2 = eq23_p2(g, t1, t2);
  const double d1 = std::hypot(P1.x, P1.y), d2 = std::hypot(P2.x - P1.x, P2.y - P1.y);
  const double m1 = 0.3 * g.link1_mass_kg, m2 = 0.6 * g.link2_mass_kg;  // "30 % ... at P1, 60 % ... at P2"
  const double G2 = d2 * m2 * std::cos(t1 + t2) * 9.81;
  const double G1 = (d1 * (m1 + m2) * std::cos(t1) + d2 * m2 * std::cos(t1 + t2)) * 9.81;
  e.step(1e-6, {0.0, 0.0}, {0.0, 0.0});
  EXPECT_NEAR(e.s.omega_radps[0] / 1e-6 * e.joint_inertia(0), -G1, 1e-9);
  EXPECT_NEAR(e.s.omega_radps[1] / 1e-6 * e.joint_inertia(1), -G2, 1e-9);
  // The plant keeps the control side's model of its geometry: a changed geometry is taken at the
  // next evaluation, the same numbers as exo_gravity's.
  EXPECT_EQ(e.gravity_nm(), exo::control::exo_gravity<double>(e.p.geom, e.s.theta_rad[0], e.s.theta_rad[1]));
  e.p.geom.link2_mass_kg *= 2.0;
  e.p.geom.phi1_rad += 0.1;
  EXPECT_EQ(e.gravity_nm(), exo::control::exo_gravity<double>(e.p.geom, e.s.theta_rad[0], e.s.theta_rad[1]));
}

TEST(SimExo, AStepIsEachJointsSemiImplicitEulerWithItsCurrentLimitAndHardStops) {
  // Both joints stepped at once (exo.hpp): joint by joint the same numbers as the scalar step
  // written out here (multiplying by 1/R and 1/J, as exo.hpp does), through the amplifiers'
  // current limit and the hard stops at either end (theta held at the stop, the velocity toward
  // it zeroed, away from it kept).
  Exo e;
  const ExoParams& p = e.p;
  Rng rng(11);
  int limited = 0, stopped = 0;
  for (int n = 0; n < 20000; ++n) {
    ExoState s0{};
    for (unsigned i = 0; i < 2; ++i) {
      const double span = p.theta_max_rad[i] - p.theta_min_rad[i];
      s0.theta_rad[i] = p.theta_min_rad[i] + (1.2 * rng.uniform() - 0.1) * span;
      s0.omega_radps[i] = 40.0 * (rng.uniform() - 0.5);
    }
    const std::array<double, 2> dac{20.0 * (rng.uniform() - 0.5), 20.0 * (rng.uniform() - 0.5)};
    const std::array<double, 2> ext{0.2 * rng.normal(), 0.2 * rng.normal()};
    const std::array<double, 2> grav{0.1 * rng.normal(), 0.1 * rng.normal()};
    const double dt = n % 2 ? 1e-4 : 1e-2;
    e.s = s0;
    e.step(dt, dac, ext, grav);
    for (unsigned i = 0; i < 2; ++i) {
      double w = s0.omega_radps[i], th = s0.theta_rad[i];
      double cur = (p.amp_gain_v_per_v[i] * dac[i] - p.torque_const_nm_per_a[i] * (w * p.gear_ratio[i])) * (1.0 / p.winding_ohm[i]);
      if (cur > p.current_limit_a[i] || cur < -p.current_limit_a[i]) ++limited;
      cur = std::min(std::max(cur, -p.current_limit_a[i]), p.current_limit_a[i]);
      const double tau = p.gear_ratio[i] * p.torque_const_nm_per_a[i] * cur - p.viscous_nms[i] * w - grav[i] + ext[i];
      w += dt * tau * (1.0 / (p.link_inertia_kgm2[i] + p.gear_ratio[i] * p.gear_ratio[i] * p.rotor_inertia_kgm2[i]));
      th += dt * w;
      if (th > p.theta_max_rad[i]) {
        th = p.theta_max_rad[i];
        w = std::min(w, 0.0);
        ++stopped;
      } else if (th < p.theta_min_rad[i]) {
        th = p.theta_min_rad[i];
        w = std::max(w, 0.0);
        ++stopped;
      }
      ASSERT_EQ(e.s.motor_current_a[i], cur) << n << " " << i;
      ASSERT_EQ(e.s.omega_radps[i], w) << n << " " << i;
      ASSERT_EQ(e.s.theta_rad[i], th) << n << " " << i;
    }
  }
  EXPECT_GT(limited, 1000);
  EXPECT_GT(stopped, 1000);
}

TEST(SimExo, MotorStallTorquePerVoltIsTheRigsScale) {
  // Held at the home pose with gravity off: the joint torque per DAC volt at stall is the
  // rig's kExoNmPerVolt (gain / R * kt * gear).
  Exo e;
  e.p.geom.gravity_mps2 = 0.0;
  const double J = e.joint_inertia(0);
  e.step(1e-6, {1.0, 0.0}, {0.0, 0.0});
  EXPECT_NEAR(e.s.omega_radps[0] / 1e-6 * J, exo::rig::kExoNmPerVolt[0], 1e-9);
}

// ---- PUMA
TEST(SimPuma, CompositeRigidBodyMassMatrixEqualsTheSharedRne) {
  Puma p;
  const Vec6 poses[3] = {{0.3, -1.0, 1.2, 0.4, 0.5, 0.6}, {0, 0, 0, 0, 0, 0}, {-2.0, 0.4, -0.3, 2.5, -1.2, 3.0}};
  for (const auto& q : poses) {
    double M[36];
    p.mass_matrix(q, M);
    exo::control::puma::Vec6 Q;
    for (int i = 0; i < 6; ++i) Q[i] = q[static_cast<unsigned>(i)];
    const auto ref = exo::control::puma::mass_matrix(Q, true);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) EXPECT_NEAR(M[i * 6 + j], ref(i, j), 1e-12) << i << "," << j;
  }
}

TEST(SimPuma, SpecialisedRneBiasEqualsTheSharedRne) {
  Puma p;
  const Vec6 q{0.3, -1.0, 1.2, 0.4, 0.5, 0.6}, qd{0.5, 0.2, -0.3, 1, 1, 1};
  exo::control::puma::Vec6 Q, QD;
  for (int i = 0; i < 6; ++i) {
    Q[i] = q[static_cast<unsigned>(i)];
    QD[i] = qd[static_cast<unsigned>(i)];
  }
  exo::control::puma::RneOptions opt;
  opt.motor_inertia = false;
  const auto ref = exo::control::puma::bias(Q, QD, opt);
  const Vec6 h = p.bias_nm(q, qd);
  for (unsigned i = 0; i < 6; ++i) EXPECT_NEAR(h[i], ref[static_cast<int>(i)], 1e-12) << i;
}

double max_kinetic(const Puma& p, const Vec6& q, const Vec6& qd) {
  double M[36];
  p.mass_matrix(q, M);
  double ke = 0;
  for (unsigned i = 0; i < 6; ++i)
    for (unsigned j = 0; j < 6; ++j) ke += 0.5 * qd[i] * M[i * 6 + j] * qd[j];
  return ke;
}

void free_swing_drift(PumaIntegrator integ, double& drift_j, double& ke_peak_j) {
  Puma p;
  p.integrator = integ;
  p.p.friction = false;
  for (unsigned i = 0; i < 6; ++i) {  // no stops: a free swing
    p.p.q_min_rad[i] = -100;
    p.p.q_max_rad[i] = 100;
  }
  p.s.q_rad = {0.3, -0.2, 0.4, 0.4, 0.5, 0.6};
  p.s.qd_radps = {0.5, 0.2, -0.3, 1, 1, 1};
  const double e0 = p.energy_j(p.s.q_rad, p.s.qd_radps);
  drift_j = 0;
  ke_peak_j = 0;
  for (int k = 0; k < 10000; ++k) {  // 1 s at 10 kHz
    p.step(1e-4, Vec6{}, V3{}, false);
    drift_j = std::fmax(drift_j, std::fabs(p.energy_j(p.s.q_rad, p.s.qd_radps) - e0));
    ke_peak_j = std::fmax(ke_peak_j, max_kinetic(p, p.s.q_rad, p.s.qd_radps));
  }
}

TEST(SimPuma, FreeSwingWithoutFrictionConservesEnergy) {
  // Drift measured against the peak kinetic energy of the swing (stricter than against the
  // total, whose size depends on where the potential is zeroed).
  double drift = 0, ke = 0;
  free_swing_drift(PumaIntegrator::kSemiImplicitEuler, drift, ke);  // what the board runs
  EXPECT_GT(ke, 1.0);
  EXPECT_LT(drift, 1e-3 * ke) << "drift " << drift << " J of " << ke << " J";
  free_swing_drift(PumaIntegrator::kRk4, drift, ke);
  EXPECT_LT(drift, 1e-6 * ke);
}

TEST(SimPuma, GravityTorqueHoldsTheArmStill) {
  Puma p;
  p.p.friction = false;
  exo::control::puma::Vec6 Q;
  for (int i = 0; i < 6; ++i) Q[i] = p.s.q_rad[static_cast<unsigned>(i)];
  const auto g = exo::control::puma::gravity(Q);
  Vec6 tau{};
  for (unsigned i = 0; i < 6; ++i) tau[i] = g[static_cast<int>(i)];
  const Vec6 q0 = p.s.q_rad;
  for (int k = 0; k < 1000; ++k) p.step(1e-4, tau, V3{}, false);
  for (unsigned i = 0; i < 6; ++i) EXPECT_NEAR(p.s.q_rad[i], q0[i], 1e-9);
  // Without it the arm falls (joint 2 carries the upper arm).
  Puma f = p;
  for (int k = 0; k < 1000; ++k) f.step(1e-4, Vec6{}, V3{}, false);
  EXPECT_GT(std::fabs(f.s.q_rad[1] - q0[1]) + std::fabs(f.s.q_rad[2] - q0[2]), 1e-3);
}

TEST(SimPuma, WristForceEntersAsJacobianTransposeAndTheBrakesHold) {
  Puma p;
  V3 pos;
  double R[9], Jv[18];
  p.wrist(p.s.q_rad, pos, R, Jv);
  // Finite-difference check of the Jacobian.
  for (unsigned j = 0; j < 6; ++j) {
    Vec6 q = p.s.q_rad;
    q[j] += 1e-7;
    V3 pj;
    double Rj[9], Jj[18];
    p.wrist(q, pj, Rj, Jj);
    EXPECT_NEAR((pj.x - pos.x) / 1e-7, Jv[j], 1e-5);
    EXPECT_NEAR((pj.z - pos.z) / 1e-7, Jv[12 + j], 1e-5);
  }
  const Vec6 q0 = p.s.q_rad;
  p.step(1e-4, Vec6{100, 100, 100, 10, 10, 10}, V3{50, 0, 0}, /*brakes=*/true);
  EXPECT_EQ(p.s.q_rad, q0);
}

TEST(SimPuma, AmplifiersLimitTheTorque) {
  Puma p;
  const Vec6 t = p.applied_torque_nm(Vec6{1e3, -1e3, 0, 0, 0, 0});
  EXPECT_EQ(t[0], p.p.torque_limit_nm[0]);
  EXPECT_EQ(t[1], -p.p.torque_limit_nm[1]);
}

TEST(SimPlant, PumaEncoderCountsInvertTheRigsConversion) {
  // The firmware's conversion (rig.hpp, ROBOT.C order) applied to the plant's counts gives the
  // joint angles back to within one count.
  Plant pl;
  pl.puma.s.q_rad = {0.4, -1.2, 2.0, 1.1, -0.7, 2.5};
  double a[6];
  for (unsigned j = 0; j < 6; ++j)
    a[j] = exo::rig::kPumaRadPerCount[j] * static_cast<double>(pl.puma_encoder_counts(j) - exo::rig::kPumaEncoderOffset[j]);
  a[5] -= a[3] * exo::rig::kPumaWristCoupling[1] + a[4] * exo::rig::kPumaWristCoupling[2];
  a[4] -= a[3] * exo::rig::kPumaWristCoupling[0];
  for (unsigned j = 0; j < 6; ++j)
    EXPECT_NEAR(a[j] + exo::rig::kPumaJointOffsetRad[j], pl.puma.s.q_rad[j], 2.0 * std::fabs(exo::rig::kPumaRadPerCount[j]))
        << "joint " << j + 1;
}

// The counts as the quotients they are defined by (rig.hpp: angle / radians per count, rounded
// half away from zero), for the plant's product forms to be held to, bit for bit.
std::int64_t exo_edges_by_quotient(const Plant& pl, unsigned ch) {
  const double motor_rad = (pl.exo.s.theta_rad[ch] - exo::rig::kExoHomeRad[ch]) * pl.exo.p.gear_ratio[ch];
  return exo::round_half_away(exo::rig::kExoEncoderSign[ch] * motor_rad / 6.283185307179586 *
                              exo::rig::kExoEncoderCountsPerMotorRev);
}
std::array<std::int64_t, 6> puma_counts_by_quotient(const Vec6& q) {
  double a[6];
  for (unsigned i = 0; i < 6; ++i) a[i] = q[i] - exo::rig::kPumaJointOffsetRad[i];
  a[4] = a[4] + exo::rig::kPumaWristCoupling[0] * a[3];
  a[5] = a[5] + exo::rig::kPumaWristCoupling[1] * a[3] + exo::rig::kPumaWristCoupling[2] * a[4];
  std::array<std::int64_t, 6> c{};
  for (unsigned j = 0; j < 6; ++j) c[j] = exo::round_half_away(a[j] / exo::rig::kPumaRadPerCount[j]) + exo::rig::kPumaEncoderOffset[j];
  return c;
}

TEST(SimPlant, EncoderCountsAreTheRoundedQuotientsBitForBit) {
  // The plant multiplies by counts per radian and falls back to the quotient near a half count:
  // the same counts as the quotient for random angles over the joints' ranges and for angles a
  // few ulps either side of half a count (where the product alone could round the other way).
  Plant pl;
  Rng rng(21);
  const auto check = [&](const char* what) {
    for (unsigned ch = 0; ch < 2; ++ch) ASSERT_EQ(pl.exo_encoder_edges(ch), exo_edges_by_quotient(pl, ch)) << what << " exo " << ch;
    std::array<std::int64_t, 6> c;
    pl.puma_encoder_counts_all(c);
    ASSERT_EQ(c, puma_counts_by_quotient(pl.puma.s.q_rad)) << what;
  };
  for (int k = 0; k < 200000; ++k) {
    for (unsigned i = 0; i < 2; ++i)
      pl.exo.s.theta_rad[i] = pl.exo.p.theta_min_rad[i] + (pl.exo.p.theta_max_rad[i] - pl.exo.p.theta_min_rad[i]) * rng.uniform();
    for (unsigned j = 0; j < 6; ++j)
      pl.puma.s.q_rad[j] = exo::rig::kPumaJointMinRad[j] + (exo::rig::kPumaJointMaxRad[j] - exo::rig::kPumaJointMinRad[j]) * rng.uniform();
    check("random");
  }
  for (int k = -3000; k <= 3000; k += 7) {
    const double half = static_cast<double>(k) + 0.5;
    double th[2], q[6];
    for (unsigned i = 0; i < 2; ++i) th[i] = exo::rig::kExoHomeRad[i] + half * exo::rig::kExoRadPerCount[i];
    for (unsigned j = 0; j < 6; ++j) q[j] = exo::rig::kPumaJointOffsetRad[j] + half * exo::rig::kPumaRadPerCount[j];
    q[3] = exo::rig::kPumaJointOffsetRad[3];  // no wrist coupling: joints 5 and 6 count their own angle
    for (int u = -40; u <= 40; ++u) {
      const auto nudge = [u](double x) {
        for (int n = 0; n < (u < 0 ? -u : u); ++n) x = std::nextafter(x, u < 0 ? -HUGE_VAL : HUGE_VAL);
        return x;
      };
      for (unsigned i = 0; i < 2; ++i) pl.exo.s.theta_rad[i] = nudge(th[i]);
      for (unsigned j = 0; j < 6; ++j) pl.puma.s.q_rad[j] = nudge(q[j]);
      check("half count");
    }
  }
}

// ---- the assembled plant
TEST(SimPlant, TheCoilPushesTheFingerAndTheYokeFeelsTheReaction) {
  Plant pl;
  pl.exo.p.geom.gravity_mps2 = 0;  // unpowered motors would let the yoke sag out of the field
  pl.reset(3);
  pl.set_ao_volts(exo::rig::kAoCoil, 2.0 / exo::rig::kCoilAmpAPerVolt);  // 2 A
  for (int k = 0; k < 20; ++k) pl.step();    // 2 ms: the finger is still in the field
  EXPECT_NEAR(pl.coil.s.current_a, 2.0, 1e-5);
  EXPECT_NEAR(pl.coil_force_n(), 2.0 * exo::rig::kCoilNPerA, 1e-4);
  EXPECT_GT(pl.finger.s.pos_m, 0.0);
  EXPECT_LT(pl.exo.s.theta_rad[0], exo::rig::kExoHomeRad[0] + 1e-3);  // pushed back (or gravity)
  EXPECT_NEAR(pl.time_s(), 0.002, 1e-12);
}

// steps(n) is n steps whatever n: runs of the same plant in calls of 1, 10 and of 1 to 23 steps
// are bit for bit the same (the intents' runs over each call's span: lines, held segments, keys
// and the sine's start inside a call; the samples carried from one call into the next). A script
// changed between calls counts from the next step: a key added at the time reached gives the run
// that had it from the start (before that time the two scripts give the same values).
TEST(SimPlant, StepsInCallsOfAnyLengthAreTheSameRun) {
  const double dt = 1e-4;
  const double t_key = static_cast<double>(2500) * dt;  // a step's time, as the plant forms it
  const auto make = [&](bool key_from_start) {
    auto pl = std::make_unique<Plant>();
    pl->finger_intent.add({0.0, {0.0}, false});
    pl->finger_intent.add({0.1, {0.004}, false});
    pl->finger_intent.add({0.13, {0.5}, true});
    if (key_from_start) pl->finger_intent.add({t_key, {0.002}, false});  // a mode change: held before
    pl->finger_intent.set_sine({0.001}, 3.0, 0.0571);
    pl->distal_intent.add({0.0, {0.0}, false});
    pl->distal_intent.add({0.0837, {0.003}, false});
    pl->hand_intent.add({0.0, {0.0, 0.0, 0.0}, false});
    pl->hand_intent.add({0.3, {0.01, 0.0, -0.005}, false});
    pl->reset(5);
    pl->set_arm_power(true);
    pl->set_ao_volts(exo::rig::kAoCoil, 0.5 / exo::rig::kCoilAmpAPerVolt);  // 0.5 A
    return pl;
  };
  const auto state = [](const Plant& pl) {
    std::vector<std::uint64_t> v;
    for (double x : {pl.finger.s.pos_m, pl.finger.s.vel_mps, pl.distal.s.pos_m, pl.distal.s.vel_mps,
                     pl.coil.s.current_a, pl.exo.s.theta_rad[0], pl.exo.s.theta_rad[1], pl.exo.s.omega_radps[0],
                     pl.coil_force_n(), pl.time_s(), pl.ft_truth()[0], pl.ft_truth()[4]})
      v.push_back(std::bit_cast<std::uint64_t>(x));
    for (double x : pl.puma.s.q_rad) v.push_back(std::bit_cast<std::uint64_t>(x));
    return v;
  };
  const std::int64_t kSteps = 4000;
  const auto run = [&](int chunking, bool key_from_start) {
    auto pl = make(key_from_start);
    std::map<std::int64_t, std::vector<std::uint64_t>> states;  // after each call, by steps done
    std::int64_t done = 0, call = 0;
    while (done < kSteps) {
      std::int64_t n = chunking == 0 ? 1 : chunking == 1 ? 10 : 1 + (call * 7) % 23;
      if (!key_from_start && done < 2500 && done + n > 2500) n = 2500 - done;  // a call ends at the key
      n = std::min(n, kSteps - done);
      pl->steps(static_cast<std::uint64_t>(n));
      done += n;
      ++call;
      if (!key_from_start && done == 2500) pl->finger_intent.add({t_key, {0.002}, false});
      states[done] = state(*pl);
    }
    return states;
  };
  const auto ref = run(0, false);  // one step a call: the state after every step
  ASSERT_EQ(ref.size(), static_cast<std::size_t>(kSteps));
  const auto same_as_ref = [&](const std::map<std::int64_t, std::vector<std::uint64_t>>& r) {
    for (const auto& [done, st] : r)
      if (ref.at(done) != st) return done;
    return std::int64_t{-1};
  };
  EXPECT_EQ(same_as_ref(run(1, false)), -1);
  EXPECT_EQ(same_as_ref(run(2, false)), -1);
  EXPECT_EQ(same_as_ref(run(2, true)), -1);  // the key from the start: the same run
}

TEST(SimPlant, InjectedFaultsFollowTheirSchedule) {
  Plant pl;
  pl.faults[0] = FaultSpec{InjectedFault::kEncoderGlitch, 0.005, 0.002, Card::kEnc, 1, 400};
  pl.faults[1] = FaultSpec{InjectedFault::kPsdSaturation, 0.003, 0.0, Card::kMio, 0, 0};
  pl.fault_count = 2;
  pl.exo.p.geom.gravity_mps2 = 0;  // keep the exoskeleton still: the counts are the glitch alone
  pl.reset(1);
  EXPECT_EQ(pl.active.bits, 0u);
  for (int k = 0; k < 40; ++k) pl.step();  // t = 4 ms
  EXPECT_TRUE(pl.active.has(InjectedFault::kPsdSaturation));
  EXPECT_EQ(pl.mio_volts(exo::rig::kMioPsd[0]), pl.psd[0].p.rail_v);
  for (int k = 0; k < 20; ++k) pl.step();  // 6 ms
  EXPECT_EQ(pl.exo_encoder_edges(1), 400);
  for (int k = 0; k < 20; ++k) pl.step();  // 8 ms: the glitch is over
  EXPECT_EQ(pl.exo_encoder_edges(1), 0);
  EXPECT_EQ(pl.injected_ever, (1u << 0) | (1u << 2));
}

}  // namespace
#endif
