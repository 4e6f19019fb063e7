// The exact stability analysis: its limits against the closed forms, and against a brute-force
// simulation of the firmware's own wall law (Wall + FilteredDifferentiator) on a continuous finger.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <string>
#include <vector>

#include "firmware/control/admission.hpp"
#include "firmware/control/environments.hpp"
#include "firmware/control/filters.hpp"
#include "firmware/control/scene_toml.hpp"
#include "firmware/control/stability.hpp"

using namespace exo::control;

TEST(Stability, HeavyFingerNoFilterApproachesColgateBrown) {
  const LoopModel l{1e-3, 0.0, 0.0};
  double prev_err = 1e9;
  for (double mh : {0.1, 1.0, 10.0, 100.0}) {
    const FingerModel f{mh, 2.0, 0.0};
    const double k = stability_limits(f, l, 0.0).k_max_npm;
    const double err = std::fabs(k - 2.0 * 2.0 / 1e-3);
    EXPECT_LT(err, prev_err) << mh;  // converges as the finger gets heavy
    prev_err = err;
  }
  EXPECT_LT(prev_err / 4000.0, 1e-3);
  EXPECT_NEAR(colgate_brown_limit({100.0, 2.0, 0.0}, l, 0.0), 4000.0, 1e-9);
}

TEST(Stability, HeavyFingerWithDampingStabilityAbovePassivity) {
  const LoopModel l{1e-3, 0.0, 0.0};
  const FingerModel f{100.0, 2.0, 0.0};
  for (double b : {0.5, 1.0, 2.0, 10.0}) {
    const StabilityResult r = stability_limits(f, l, b);
    std::printf("B %5.1f: K_max %9.1f  2(Bh+B)/T %9.1f  passivity 2(Bh-B)/T %9.1f\n", b, r.k_max_npm,
                2 * (2.0 + b) / 1e-3, r.colgate_brown_npm);
    EXPECT_NEAR(r.k_max_npm, 2 * (2.0 + b) / 1e-3, 2e-3 * 2 * (2.0 + b) / 1e-3) << b;
    EXPECT_GT(r.k_max_npm, r.colgate_brown_npm);
    EXPECT_NEAR(r.colgate_brown_npm, 2 * (2.0 - b) / 1e-3, 1e-9);
  }
}

TEST(Stability, SpectralRadiusCrossesOneAtKmax) {
  const FingerModel f{0.02, 2.5, 0.0};
  const LoopModel l{1e-3, 5.0, 0.25e-3};
  const StabilityResult r = stability_limits(f, l, 2.0);
  ASSERT_GT(r.k_max_npm, 100.0);
  EXPECT_LT(spectral_radius(f, l, 0.999 * r.k_max_npm, 2.0), 1.0);
  EXPECT_GT(spectral_radius(f, l, 1.001 * r.k_max_npm, 2.0), 1.0);
}

TEST(Stability, Eq434ClosedFormValue) {
  // Bh coth(Bh T / 2 Mh) - B over (T/2 + tau), by hand: Mh 0.05, Bh 2, B 10, 5 Hz.
  const FingerModel f{0.05, 2.0, 0.0};
  const LoopModel l{1e-3, 5.0, 0.0};
  const double x = 2.0 * 1e-3 / (2 * 0.05);
  const double tau = 1.0 / (2 * M_PI * 5.0);
  EXPECT_NEAR(eq434_limit(f, l, 10.0), (2.0 / std::tanh(x) - 10.0) / (0.5e-3 + tau), 1e-9);
}

namespace {

// Brute force: the continuous finger (RK4, 200 substeps per tick) under the zero-order-held force
// of the firmware's Wall law, fed by the firmware's velocity estimate, with the computation delay.
// The finger is pushed into the wall by a constant user force so that it stays in contact.
struct BruteForce {
  FingerModel f;
  LoopModel l;
  double k, b;
  double push_n = 3.0;

  // Deviation of the penetration from its equilibrium at each tick.
  std::vector<double> run(double dev0_m, int ticks) const {
    const double eq_pen = push_n / (k + f.stiffness_npm);
    Wall<double> wall(WallParams{0.0, Side::kBelow, k, b});
    FilteredDifferentiator<double> vel(l.filter_hz, l.dt_s);
    double x = -(eq_pen + dev0_m), v = 0.0;
    vel.reset(x);
    const double dticks = l.delay_s / l.dt_s;
    const int m = static_cast<int>(std::floor(dticks + 1e-12));
    const double delta = dticks - m;
    std::deque<double> hist(static_cast<std::size_t>(m + 2), k * eq_pen);  // u[n], u[n-1], ... at rest
    std::vector<double> out;
    const int sub = 200;
    const double h = l.dt_s / sub;
    for (int n = 0; n < ticks; ++n) {
      out.push_back(-x - eq_pen);
      const double u = wall.force(x, vel.update(x));
      hist.push_front(u);
      hist.pop_back();
      for (int s = 0; s < sub; ++s) {
        const double fu = (s + 0.5) * h < delta * l.dt_s ? hist[static_cast<std::size_t>(m + 1)]
                                                         : hist[static_cast<std::size_t>(m)];
        auto acc = [&](double xx, double vv) { return (-f.damping_nspm * vv - f.stiffness_npm * xx + fu - push_n) / f.mass_kg; };
        const double k1x = v, k1v = acc(x, v);
        const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
        const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
        const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
        x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
        v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      }
    }
    return out;
  }
};

// The same initial deviation propagated by the analysis' state matrix.
std::vector<double> propagate(const FingerModel& f, const LoopModel& l, double k, double b, double dev0, int ticks) {
  double a[kMaxStates * kMaxStates];
  const int n = closed_loop_matrix(f, l, k, b, a);
  std::vector<double> z(static_cast<std::size_t>(n), 0.0), z2(z);
  z[0] = dev0;
  z[2] = dev0;  // x[n-1]: at rest
  std::vector<double> out;
  for (int t = 0; t < ticks; ++t) {
    out.push_back(z[0]);
    for (int r = 0; r < n; ++r) {
      double s = 0;
      for (int c = 0; c < n; ++c) s += a[r * n + c] * z[static_cast<std::size_t>(c)];
      z2[static_cast<std::size_t>(r)] = s;
    }
    z.swap(z2);
  }
  return out;
}

double envelope_rate(const std::vector<double>& x, int from, int to, int win) {
  auto peak = [&](int at) {
    double p = 0;
    for (int i = at; i < at + win; ++i) p = std::max(p, std::fabs(x[static_cast<std::size_t>(i)]));
    return p;
  };
  return std::pow(peak(to) / peak(from), 1.0 / (to - from));
}

}  // namespace

TEST(Stability, MatrixAgreesWithBruteForceSimulation) {
  struct Case {
    FingerModel f;
    LoopModel l;
    double b;
  };
  const Case cases[] = {
      {{0.02, 2.5, 0.0}, {1e-3, 5.0, 0.25e-3}, 2.0},  // the admission model
      {{0.05, 1.0, 0.0}, {1e-3, 0.0, 0.0}, 1.0},      // Colgate-Brown's setting
      {{0.05, 2.0, 50.0}, {1e-3, 20.0, 1.4e-3}, 5.0},  // finger stiffness, longer delay
  };
  for (const Case& c : cases) {
    const double kmax = stability_limits(c.f, c.l, c.b).k_max_npm;
    ASSERT_GT(kmax, 100.0);
    for (double frac : {0.8, 1.2}) {
      const double k = frac * kmax;
      const BruteForce bf{c.f, c.l, k, c.b, 3.0};
      const double dev0 = 1e-7;  // small: the finger stays in contact while it grows
      const int ticks = 400;
      const auto sim = bf.run(dev0, ticks);
      const auto lin = propagate(c.f, c.l, k, c.b, dev0, ticks);
      double worst = 0, scale = 0;
      for (int i = 0; i < ticks; ++i) {
        worst = std::max(worst, std::fabs(sim[static_cast<std::size_t>(i)] - lin[static_cast<std::size_t>(i)]));
        scale = std::max(scale, std::fabs(lin[static_cast<std::size_t>(i)]));
      }
      EXPECT_LT(worst / scale, 1e-6) << "K " << k << " B " << c.b;
      std::printf("K %8.1f B %4.1f: matrix vs simulation %.2e (relative), rho %.5f, simulated rate %.5f\n", k, c.b,
                  worst / scale, spectral_radius(c.f, c.l, k, c.b), envelope_rate(sim, 150, 330, 60));
      // Growth per tick: the simulation's envelope against the spectral radius.
      const double rho = spectral_radius(c.f, c.l, k, c.b);
      const double rate = envelope_rate(sim, 150, 330, 60);
      EXPECT_NEAR(rate, rho, 2e-3) << "K " << k;
      EXPECT_EQ(rate < 1.0, frac < 1.0) << "K " << k;
    }
  }
}

namespace {
Scene one_wall(double k_npm, double b_nspm) {
  Scene s;
  set_name(s.name, "t");
  s.count = 1;
  set_name(s.prims[0].name, "w");
  s.prims[0].kind = PrimitiveKind::kWall;
  s.prims[0].wall = WallParams{-0.1, Side::kBelow, k_npm, b_nspm};
  return s;
}
}  // namespace

TEST(Admission, TheDissertationsWallsAndTheWorstUser) {
  const AdmissionTable& t = image_admission_table();
  auto verdict = [&](double k, double b) {
    const Scene s = one_wall(k, b);
    std::array<PrimitiveVerdict, kMaxPrimitives> v{};
    const SceneError e = admit(s, t, &v);
    const SceneError ex = admit_exact(s, AdmissionConfig{}, nullptr);
    EXPECT_EQ(e.ok(), ex.ok()) << k << " " << b;  // the table agrees with the exact check here
    return e;
  };
  EXPECT_TRUE(verdict(2333.0, 2.0).ok());    // Fig. 5-6
  EXPECT_TRUE(verdict(2000.0, 10.0).ok());   // Fig. 4-15(b): stable, well damped
  const SceneError e = verdict(4000.0, 10.0);  // Fig. 4-15(g): always unstable
  EXPECT_FALSE(e.ok());
  EXPECT_STREQ(e.primitive.data(), "w");
  EXPECT_STREQ(e.field.data(), "k_npm");
  EXPECT_DOUBLE_EQ(e.value, 4000.0);
  EXPECT_NEAR(e.limit, 0.8 * stability_limits(kWorstUser, kLoopAsImplemented, 10.0).k_max_npm, 0.01 * e.limit);
  // The table is conservative everywhere on the grid's range, and under the exact limit by at most
  // kAdmissionTableErrorMax (the documented price of one verdict on both sides: docs/scenes.md).
  double worst = 0.0, worst_b = 0.0;
  const double last_stable_b = t.grid_b(42);
  ASSERT_GT(t.grid_k(42), 0.0);
  ASSERT_EQ(t.grid_k(43), 0.0);
  for (double b = 0.0; b <= 100.0; b += 0.37) {
    const double exact = stability_limits(kWorstUser, kLoopAsImplemented, b, 1e6, 1e-9).k_max_npm;
    EXPECT_LE(t.k_max(b), exact) << b;
    if (b <= last_stable_b && 1.0 - t.k_max(b) / exact > worst) worst = 1.0 - t.k_max(b) / exact, worst_b = b;
    if (b > last_stable_b) {
      EXPECT_EQ(t.k_max(b), 0.0) << b;
    }
  }
  std::printf("the table's K_max under the exact one by at most %.2f %% (at B %.2f N s/m)\n", 100 * worst, worst_b);
  EXPECT_LE(worst, kAdmissionTableErrorMax);
}

// 2650 N/m at 2 N s/m is within 0.8 of the exact K_max (3316 N/m: 2653) but not of the table's
// (3309.5 N/m: 2647.6): the one verdict is the table's, a refusal, on every side.
TEST(Admission, OneVerdictTheTables) {
  const Scene s = one_wall(2650.0, 2.0);
  EXPECT_TRUE(admit_exact(s, AdmissionConfig{}, nullptr).ok());
  const SceneError e = admit(s, image_admission_table(), nullptr);
  EXPECT_FALSE(e.ok());
  EXPECT_LT(e.limit, 2650.0);
  EXPECT_GT(e.limit, 0.8 * 3316.0 * (1.0 - kAdmissionTableErrorMax));
  EXPECT_EQ(image_admission_table().config(), AdmissionConfig{});
}

TEST(Admission, ButtonSlopeYoyoCouplingAndMass) {
  Scene s;
  set_name(s.name, "t");
  s.count = 3;
  set_name(s.prims[0].name, "b");
  s.prims[0].kind = PrimitiveKind::kButton;
  s.prims[0].button.pos_m = 0.0;
  s.prims[0].button.x2_m = 0.0005;  // 2.5 N over 0.5 mm: a 5000 N/m ramp
  set_name(s.prims[1].name, "y");
  s.prims[1].kind = PrimitiveKind::kYoyo;
  set_name(s.prims[2].name, "m");
  s.prims[2].kind = PrimitiveKind::kMass;
  s.prims[2].mass.mass_kg = 1.0;
  std::array<PrimitiveVerdict, kMaxPrimitives> v{};
  SceneError e = admit_exact(s, AdmissionConfig{}, &v);
  EXPECT_FALSE(e.ok());
  EXPECT_STREQ(e.field.data(), "f_detent_n");
  EXPECT_NEAR(v[0].k_npm, 5000.0, 1e-9);
  EXPECT_TRUE(v[1].ok);
  EXPECT_FALSE(v[2].ok);
  s.prims[0].button.x2_m = 0.004;
  e = admit_exact(s, AdmissionConfig{}, &v);
  EXPECT_STREQ(e.primitive.data(), "m");
  EXPECT_STREQ(e.field.data(), "mass_kg");
  s.prims[2].mass.mass_kg = 5.0;
  EXPECT_TRUE(admit_exact(s, AdmissionConfig{}, &v).ok());
}

// The PUMA's modes against the arm model (admission.hpp): the force-to-acceleration feedthrough G
// times the user's arm mass (2 kg) must stay within the margin: M >= 2.5 kg, B >= Kv 2.5 kg =
// 150 N s/m, K >= Kp 2.5 kg = 2250 N/m. Fig. 3-11's 2 kg is refused, Fig. 3-10's 5 kg admitted;
// the dissertation's position stiffnesses (1000, 500, 200 N/cm) are all over the model's minimum.
TEST(Admission, PumaModesAgainstTheArmModel) {
  Scene s;
  set_name(s.name, "p");
  s.count = 1;
  set_name(s.prims[0].name, "m");
  s.prims[0].kind = PrimitiveKind::kMass;
  MassParams& m = s.prims[0].mass;
  const AdmissionConfig cfg{};
  struct Case {
    MassMode mode;
    double mass_kg, rate_b_nspm, k_npm;
    bool ok;
    const char* field;
    double min_value;
  } cases[] = {
      {MassMode::kAcceleration, 2.0, 200, 1e5, false, "mass_kg", 2.5},
      {MassMode::kAcceleration, 5.0, 200, 1e5, true, "mass_kg", 2.5},
      {MassMode::kVelocity, 2.0, 100, 1e5, false, "rate_b_nspm", 150.0},
      {MassMode::kVelocity, 2.0, 200, 1e5, true, "rate_b_nspm", 150.0},
      {MassMode::kPosition, 2.0, 200, 1e5, true, "k_npm", 2250.0},
      {MassMode::kPosition, 2.0, 200, 2e4, true, "k_npm", 2250.0},
      {MassMode::kPosition, 2.0, 200, 2000, false, "k_npm", 2250.0},
      {MassMode::kDualLoop, 2.0, 200, 5e4, true, "k_npm", 2250.0},
  };
  for (const Case& c : cases) {
    m.mode = c.mode;
    m.mass_kg = c.mass_kg;
    m.rate_b_nspm = c.rate_b_nspm;
    m.k_npm = c.k_npm;
    const PumaModeLimit l = puma_mode_limit(m, cfg.arm, cfg.margin);
    EXPECT_STREQ(l.field, c.field);
    EXPECT_NEAR(l.min_value, c.min_value, 1e-9) << to_string(c.mode);
    const SceneError e = admit_exact(s, cfg, nullptr);
    EXPECT_EQ(e.ok(), c.ok) << to_string(c.mode) << " " << e.reason.data();
    if (!c.ok) {
      EXPECT_STREQ(e.field.data(), c.field);
      EXPECT_NEAR(e.limit, c.min_value, 1e-9);
    }
  }
}

// The shipped Fig. 3-10 / 3-11 scenes: the 5 kg mass is admitted, the 2 kg one refused at its
// field with the arm model's 2.5 kg (its override twin is what scenarios/puma_fig311_2kg.toml runs).
TEST(Admission, TheFigureThreeElevenMassIsRefused) {
  const auto load = [](const char* path, Scene& s) {
    std::FILE* f = std::fopen(path, "rb");
    if (!f) return false;
    std::string text;
    char buf[512];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
    std::fclose(f);
    SceneParseError e;
    return parse_scene_toml(text, path, s, e);
  };
  Scene five, two, two_override;
  ASSERT_TRUE(load("scenarios/scenes/fig310_mass5.toml", five));
  ASSERT_TRUE(load("scenarios/scenes/fig311_mass2.toml", two));
  ASSERT_TRUE(load("scenarios/scenes/fig311_mass2_override.toml", two_override));
  EXPECT_TRUE(admit_exact(five, AdmissionConfig{}, nullptr).ok());
  const SceneError e = admit_exact(two, AdmissionConfig{}, nullptr);
  EXPECT_FALSE(e.ok());
  EXPECT_STREQ(e.field.data(), "mass_kg");
  EXPECT_DOUBLE_EQ(e.value, 2.0);
  EXPECT_DOUBLE_EQ(e.limit, 2.5);
  EXPECT_FALSE(two.admission_override);
  EXPECT_TRUE(two_override.admission_override);
  EXPECT_EQ(two_override.prims[0].mass.mass_kg, 2.0);
}
