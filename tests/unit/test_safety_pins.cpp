// Safety behaviours pinned so that breaking one fails a test (each is a mutation `make mutate`
// applies, tests/mutate/mutations.txt): over-current and the current limit in both directions;
// what the cards hold on the tick SAFE_STOP latches; no environment force outside contact at any
// velocity; every environment passive over random closed paths; the task table's phases.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string_view>

#include "firmware/app/supervisor.hpp"
#include "firmware/control/coil.hpp"
#include "firmware/control/environments.hpp"
#include "firmware/control/exo.hpp"
#include "firmware/control/scene.hpp"
#if __has_include("emu/cards.hpp")
#include <memory>
#include <string>
#include <vector>

#include "firmware/app/app.hpp"
#include "firmware/rig/exo_geometry.hpp"
#include "firmware/rig/rig.hpp"
#include "tests/support/sim_app.hpp"
#endif

using namespace exo;
using namespace exo::control;

namespace {

// ------------------------------------------------------------------ over-current, current limit

// The monitored coil current beyond +-5.5 A for 3 ticks latches over-current, whichever its sign;
// 5.4 A of either sign (the written command 5 A, inside the mismatch bound) never does.
TEST(SafetyPins, OverCurrentLatchesInBothDirections) {
  for (const double sign : {1.0, -1.0}) {
    for (const double amps : {6.0, 5.4}) {
      app::SafetyMonitor m;
      m.configure(app::SafetyLimits{});
      app::Supervisor sup;
      sup.init_done();
      ASSERT_TRUE(sup.activate());
      app::SensorFrame s{};
      app::ActuatorFrame cmd{};
      s.coil_current_a = cmd.coil_current_a = sign * amps;
      int latched_at = 0;
      for (int tick = 1; tick <= 5 && !latched_at; ++tick) {
        m.check(s, cmd, true, sup, control::exo_gravity(rig::kExoGeometry, s.exo_theta_rad[0], s.exo_theta_rad[1]));
        m.note_written(cmd);
        if (sup.safe_stop()) latched_at = tick;
      }
      if (amps > 5.5) {
        EXPECT_EQ(latched_at, 3) << sign * amps << " A";
        EXPECT_EQ(sup.first_cause(), Fault::kCoilOverCurrent) << sign * amps << " A";
      } else {
        EXPECT_EQ(latched_at, 0) << sign * amps << " A: " << to_string(sup.first_cause());
      }
    }
  }
}

// The coil command saturates at +-5 A (9.4 N / 1.88 N/A, the amplifier's 5 A) in both directions,
// however large the requested force, and keeps the sign.
TEST(SafetyPins, CoilCurrentLimitHoldsInBothDirections) {
  for (const double sign : {1.0, -1.0}) {
    CoilCommand<double> c;
    c.configure(CoilParams{1.88, 5.0, 9.4, 2000.0, 1e-3});
    c.reset();
    double i = 0.0, peak = 0.0;
    for (int k = 0; k < 20; ++k) {
      i = c.update(sign * 1000.0, true);
      peak = std::fmax(peak, std::fabs(i));
    }
    EXPECT_DOUBLE_EQ(i, sign * 5.0);
    EXPECT_LE(peak, 5.0);
    EXPECT_LE(std::fabs(c.force()), 9.4);
  }
}

// ------------------------------------------------------------------ no force outside contact

// Speeds from creeping to far beyond any finger's (10 m/s), towards and away from the surface.
const double kSpeeds[] = {-10.0, -2.0, -0.5, -0.1, -0.01, -1e-4, 0.0, 1e-4, 0.01, 0.1, 0.5, 2.0, 10.0};
// Distances outside the surface, from touching to 5 cm.
const double kGaps[] = {0.0, 1e-7, 1e-4, 1e-3, 0.01, 0.05};

double outside(double surface, Side side, double gap) { return side == Side::kBelow ? surface + gap : surface - gap; }

TEST(SafetyPins, NoWallButtonOrClayForceOutsideContactAtAnySpeed) {
  for (const Side side : {Side::kBelow, Side::kAbove}) {
    const Wall<double> w(WallParams{0.01, side, 20000.0, 100.0});
    ButtonParams bp;
    bp.pos_m = 0.01;
    bp.side = side;
    bp.b_nspm = 100.0;
    ClayParams cp;
    cp.pos_m = 0.01;
    cp.side = side;
    cp.k_npm = 20000.0;
    cp.b_nspm = 100.0;
    for (const double gap : kGaps) {
      for (const double v : kSpeeds) {
        const double x = outside(0.01, side, gap);
        Button<double> b(bp);
        Clay<double> c(cp);
        EXPECT_EQ(w.force(x, v), 0.0) << "wall gap " << gap << " v " << v;
        EXPECT_EQ(b.force(x, v), 0.0) << "button gap " << gap << " v " << v;
        EXPECT_EQ(c.force(x, v, 1e-3), 0.0) << "clay gap " << gap << " v " << v;
      }
    }
  }
}

// ------------------------------------------------------------------ passivity

// A random closed path of the finger: x(t) = c + sum a_i (1 - cos(2 pi n_i t / T)), back at its
// start with zero velocity at t = T.
struct Path {
  double c, T;
  double a[3];
  int n[3];
  double x(double t) const {
    double s = c;
    for (int i = 0; i < 3; ++i) s += a[i] * (1.0 - std::cos(2.0 * M_PI * n[i] * t / T));
    return s;
  }
  double v(double t) const {
    double s = 0.0;
    for (int i = 0; i < 3; ++i) s += a[i] * 2.0 * M_PI * n[i] / T * std::sin(2.0 * M_PI * n[i] * t / T);
    return s;
  }
};

// Paths that start outside the surface at `surface` (side below: the solid is x < surface) and
// reach up to 15 mm into it, at speeds up to about 1 m/s.
Path random_path(std::mt19937& g, double surface, Side side) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Path p{};
  p.T = 0.2 + 1.8 * u(g);
  const double dir = side == Side::kBelow ? -1.0 : 1.0;  // into the solid
  p.c = surface - dir * 0.002 * u(g);
  for (int i = 0; i < 3; ++i) {
    p.n[i] = 1 + static_cast<int>(4.0 * u(g));
    p.a[i] = dir * 0.005 * (u(g) - 0.15);
  }
  return p;
}

// Energy the environment gives the finger along the path: sum F(x_mid, v_mid) dx (midpoint rule,
// exact for the linear springs). Its error is bounded by sum |F_k - F_k-1| |dx|: K dx^2 where the
// force is smooth, the step times dx where it jumps (the button's f_init at contact, its detent
// and drop, the plastic yield). Passive: the energy never above that bound.
struct Energy {
  double into_finger = 0.0, error_bound = 0.0, work = 0.0;
};
template <class F>
Energy energy_into_finger(const Path& p, double dt, F&& force) {
  Energy e;
  double last = 0.0;
  for (double t = 0.0; t < p.T - 1e-12; t += dt) {
    const double tm = t + dt / 2, dx = p.x(t + dt) - p.x(t);
    const double f = force(p.x(tm), p.v(tm));
    e.into_finger += f * dx;
    e.error_bound += std::fabs(f - last) * std::fabs(dx);
    e.work += std::fabs(f * dx);
    last = f;
  }
  return e;
}

constexpr int kPaths = 100;

// Static maps (wall, button with its click hysteresis, clay with its plastic flow), any K and
// B >= 0 inside SceneLimits: the energy the finger receives over a closed path is <= 0 (up to
// the integration's 1e-6 of the work done either way).
TEST(SafetyPins, EveryEnvironmentIsPassiveOverRandomClosedPaths) {
  std::mt19937 g(20261216);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int contact_paths = 0;
  for (int k = 0; k < kPaths; ++k) {
    const Side side = k % 2 ? Side::kAbove : Side::kBelow;
    const double surface = 0.01;
    const Path p = random_path(g, surface, side);
    const double kk = 100.0 + 19900.0 * u(g), b = (k % 5 == 0) ? 0.0 : 20.0 * u(g);
    Wall<double> w(WallParams{surface, side, kk, b});
    ButtonParams bp;
    bp.pos_m = surface;
    bp.side = side;
    bp.b_nspm = b;
    bp.f_detent_n = 1.0 + 4.0 * u(g);
    bp.f_drop_n = bp.f_detent_n * u(g);
    Button<double> bt(bp);
    ClayParams cp;
    cp.pos_m = surface;
    cp.side = side;
    cp.k_npm = kk;
    cp.b_nspm = b;
    cp.yield_force_n = 0.5 + 8.0 * u(g);
    Clay<double> cl(cp);
    const double dt = 1e-4;
    const Energy ew = energy_into_finger(p, dt, [&](double x, double v) { return w.force(x, v); });
    EXPECT_LE(ew.into_finger, ew.error_bound + 1e-12) << "wall K " << kk << " B " << b << " path " << k;
    if (ew.work > 1e-4) ++contact_paths;
    const Energy eb = energy_into_finger(p, dt, [&](double x, double v) { return bt.force(x, v); });
    EXPECT_LE(eb.into_finger, eb.error_bound + 1e-12) << "button B " << b << " path " << k;
    const Energy ec = energy_into_finger(p, dt, [&](double x, double v) { return cl.force(x, v, dt); });
    EXPECT_LE(ec.into_finger, ec.error_bound + 1e-12) << "clay K " << kk << " B " << b << " path " << k;
  }
  EXPECT_GT(contact_paths, kPaths / 2) << "most paths press into the surface";
}

// The yo-yo's law (eq. 5.3, RK4) integrated in 0.1 ms steps (the 1 ms sampling's own energy,
// Colgate's K T / 2 against the finger's damping, is admission's business, docs/control.md; here
// the 0.1 ms hold's K dt / 2 is allowed for): starting at
// rest under the finger, the finger gets no energy back over a closed path, since the coupling's
// stored energy (spring and gravity) is least at that rest, for any B >= 0.
TEST(SafetyPins, YoyoIsPassiveOverRandomClosedPaths) {
  std::mt19937 g(1997);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double dt = 1e-4;
  for (int k = 0; k < kPaths; ++k) {
    const Path p = random_path(g, 0.0, Side::kBelow);
    YoyoParams yp;
    yp.mass_kg = 0.01 + 0.5 * u(g);
    yp.k_npm = 1.0 + 200.0 * u(g);
    yp.b_nspm = (k % 5 == 0) ? 0.0 : 2.0 * u(g);
    yp.gravity_mps2 = -9.81 * u(g);
    Yoyo<double> y(yp, dt);
    y.reset(p.x(0.0));
    double v2dt = 0.0;  // the step's hold of the finger leaks at most K dt / 2 of damping (Colgate)
    const Energy e = energy_into_finger(p, dt, [&](double x, double v) {
      v2dt += v * v * dt;
      return y.step(x, v);
    });
    EXPECT_LE(e.into_finger, e.error_bound + 0.5 * yp.k_npm * dt * v2dt + 1e-12) << "yo-yo M " << yp.mass_kg << " K " << yp.k_npm << " B " << yp.b_nspm;
  }
}

// The PUMA's virtual mass (semi-implicit Euler, speed limit): the hand's work on it is never less
// than the mass's kinetic plus gravitational energy gained, whatever the hand does (B >= 0), so
// over a path that ends at rest where it started the hand gets no energy back.
TEST(SafetyPins, VirtualMassIsPassiveForAnyHandForce) {
  std::mt19937 g(356);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double dt = 1e-3;
  for (int k = 0; k < kPaths; ++k) {
    MassParams mp;
    mp.mass_kg = 0.5 + 20.0 * u(g);
    mp.b_nspm = (k % 4 == 0) ? 0.0 : 50.0 * u(g);
    mp.gravity_mps2 = -9.81 * u(g);
    mp.max_speed_mps = 0.1 + u(g);
    VirtualMass<double> m(mp, dt);
    m.reset({0.0, 0.0, 0.0});
    double w = 0.0, scale = 0.0;
    std::array<double, 3> f{};
    for (int n = 0; n < 1500; ++n) {
      if (n % 50 == 0)
        for (double& fi : f) fi = 40.0 * (u(g) - 0.5);
      const auto x0 = m.position();
      m.step(f);
      for (int i = 0; i < 3; ++i) {
        w += f[i] * (m.position()[i] - x0[i]);
        scale += std::fabs(f[i] * (m.position()[i] - x0[i]));
      }
    }
    double ke = 0.0;
    for (double vi : m.velocity()) ke += 0.5 * mp.mass_kg * vi * vi;
    const double pe = -mp.mass_kg * mp.gravity_mps2 * m.position()[2];
    // The hand's work minus the stored energy: what the environment kept (>= 0: passive).
    EXPECT_GE(w - ke - pe, -1e-6 * scale - 1e-9) << "mass " << mp.mass_kg << " B " << mp.b_nspm;
  }
}

// ------------------------------------------------------------------ the image's composition
#if __has_include("emu/cards.hpp")

// On the tick SAFE_STOP latches, the cards already hold the safe outputs: the coil amplifier's and
// both exoskeleton motors' DACs at 0 V (they were driving the wall and the tracking the tick
// before), the PUMA's power on (held, not dropped). Over-current of either sign, injected where the
// current monitor's reading shows, between the read tasks and supervise.
TEST(SafetyPins, TheCardsHoldTheSafeOutputsOnTheLatchTick) {
  for (const double amps : {6.0, -6.0}) {
    auto a = std::make_unique<app::App>();
    ASSERT_TRUE(test::open_on_sim(*a, "scenarios/haptics_wall_stable.toml"));
    sim::Plant& plant = a->platform.plant();
    std::uint64_t k = 0;
    bool driving = false;
    for (; k < 2000 && !driving; ++k) {
      test::run_tick(*a, k, k == 0 && a->supervisor.state() == app::SupervisorState::kReady);
      driving = a->supervisor.state() == app::SupervisorState::kActive && plant.ao_volts(rig::kAoCoil) != 0.0 &&
                plant.ao_volts(rig::kAoExoProximal) != 0.0 && plant.ao_volts(rig::kAoExoDistal) != 0.0;
    }
    ASSERT_TRUE(driving) << "the wall drives the coil and the exoskeleton tracks";
    std::uint32_t ticks = 0;
    for (; ticks < 10 && !a->supervisor.safe_stop(); ++ticks, ++k) {
      const exec::TickInfo info{k, k * 1'000'000ull, k * 1'000'000ull};
      app::on_tick_start(*a, info);
      for (const auto& t : app::kTaskTable) {
        if (!t.due(k)) continue;
        if (std::string_view(t.name) == "estimate") a->sensors.coil_current_a = amps;
        t.fn(*a);
      }
      app::on_idle(*a, 1'000'000);
    }
    ASSERT_TRUE(a->supervisor.safe_stop());
    EXPECT_EQ(a->supervisor.first_cause(), Fault::kCoilOverCurrent);
    EXPECT_EQ(ticks, 3u) << "3 ticks over the bound";
    EXPECT_EQ(plant.ao_volts(rig::kAoCoil), 0.0) << amps << " A";
    EXPECT_EQ(plant.ao_volts(rig::kAoExoProximal), 0.0) << amps << " A";
    EXPECT_EQ(plant.ao_volts(rig::kAoExoDistal), 0.0) << amps << " A";
    EXPECT_TRUE(plant.arm_power()) << "the PUMA is held, its power on";
  }
}

// The last clamp before the cards (RigIo::write_exo), in both directions: whatever the frame asks,
// the coil amplifier's DAC gets at most 5 A (10 V at 0.5 A/V) and each exoskeleton motor's at most
// its 2 N m limit, with the request's sign. Within a DAC step (20 V / 4096).
TEST(SafetyPins, TheCardsNeverGetMoreThanTheLimitsInEitherDirection) {
  auto a = std::make_unique<app::App>();
  ASSERT_TRUE(test::open_on_sim(*a, "scenarios/haptics_wall_stable.toml"));
  sim::Plant& plant = a->platform.plant();
  const double lsb_v = 20.0 / 4096.0;
  for (const double sign : {1.0, -1.0}) {
    app::ActuatorFrame f{};
    f.coil_current_a = sign * 50.0;
    f.exo_torque_nm = {sign * 40.0, sign * 40.0};
    a->rig.write_exo(f);
    EXPECT_NEAR(plant.ao_volts(rig::kAoCoil) * rig::kCoilAmpAPerVolt, sign * app::kCoilCurrentLimitA, lsb_v) << sign;
    EXPECT_NEAR(plant.ao_volts(rig::kAoExoProximal) * rig::kExoNmPerVolt[0], sign * rig::kExoTorqueLimitNm[0],
                lsb_v * rig::kExoNmPerVolt[0]) << sign;
    EXPECT_NEAR(plant.ao_volts(rig::kAoExoDistal) * rig::kExoNmPerVolt[1], sign * rig::kExoTorqueLimitNm[1],
                lsb_v * rig::kExoNmPerVolt[1]) << sign;
  }
}

// The executive's static task table, as docs/architecture.md describes it: every task's period and
// phase, and the order within a tick. The PUMA's read, control and write share their slots (3 ms
// period, phase 0): control on the tick's fresh joints, written the same tick (any other phase
// adds 1-2 ticks of latency to the arm's servo). The coil's chain runs every tick, read ->
// estimate -> render -> control -> supervise -> write, so the safety monitor sees this tick's
// sensors and its verdict replaces the outputs before they are written.
TEST(SafetyPins, TheTaskTablePhasesAndOrder) {
  struct Row {
    const char* name;
    std::uint32_t period, phase;
  };
  const Row expected[] = {
      {"read_exo", 1, 0},  {"read_puma", 3, 0}, {"estimate", 1, 0},  {"render", 1, 0},
      {"control_haptics", 1, 0}, {"control_puma", 3, 0}, {"supervise", 1, 0}, {"write_exo", 1, 0},
      {"write_puma", 3, 0}, {"link", 1, 0},      {"telemetry", 10, 5}, {"housekeeping", 100, 7},
  };
  ASSERT_EQ(std::size(app::kTaskTable), std::size(expected));
  for (std::size_t i = 0; i < std::size(expected); ++i) {
    EXPECT_STREQ(app::kTaskTable[i].name, expected[i].name) << i;
    EXPECT_EQ(app::kTaskTable[i].period_ticks, expected[i].period) << expected[i].name;
    EXPECT_EQ(app::kTaskTable[i].phase_ticks, expected[i].phase) << expected[i].name;
  }
  // Over 300 ticks: the PUMA's three tasks run in exactly the same ticks, in order.
  for (std::uint64_t k = 0; k < 300; ++k) {
    std::vector<std::string> due;
    for (const auto& t : app::kTaskTable)
      if (t.due(k)) due.emplace_back(t.name);
    auto pos = [&](const char* n) {
      for (std::size_t i = 0; i < due.size(); ++i)
        if (due[i] == n) return static_cast<int>(i);
      return -1;
    };
    const bool puma = pos("read_puma") >= 0;
    EXPECT_EQ(pos("control_puma") >= 0, puma) << k;
    EXPECT_EQ(pos("write_puma") >= 0, puma) << k;
    if (puma) {
      EXPECT_TRUE(pos("read_puma") < pos("control_puma") && pos("control_puma") < pos("supervise") &&
                  pos("supervise") < pos("write_puma")) << k;
    }
    EXPECT_TRUE(pos("read_exo") == 0 && pos("read_exo") < pos("estimate") && pos("estimate") < pos("render") &&
                pos("render") < pos("control_haptics") && pos("control_haptics") < pos("supervise") &&
                pos("supervise") < pos("write_exo")) << k;
  }
}

#endif

}  // namespace
