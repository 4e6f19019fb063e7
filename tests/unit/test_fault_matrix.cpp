// The fault table and its owner, through the whole image composition on the sim board: a fault
// latches its cause within the table's budget, the outputs written on the latch tick are safe (coil
// and exoskeleton at zero, the PUMA held with torque and power, or braked where its row says), the
// EMCY and 0x1001 name it, the reset clears it, and the same fault after the reset latches again.
// The fault matrix (FaultMatrix.EveryInjectionInEveryState) does this for every injectable fault in
// READY and in ACTIVE, on the virtual clock, and its measured detection times are docs/safety.md's
// matrix table (make safety-doc).
#include <gtest/gtest.h>

#if __has_include("emu/cards.hpp")
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <random>
#include <filesystem>
#include <linux/can.h>
#include <sys/socket.h>
#include <unistd.h>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "firmware/app/app.hpp"
#include "firmware/control/exo.hpp"
#include "firmware/core/fault.hpp"
#include "firmware/control/puma_control.hpp"
#include "firmware/exec/virtual_clock.hpp"
#include "firmware/link/emcy_reporter.hpp"
#include "firmware/link/slcan_stream.hpp"
#include "firmware/link/socketcan.hpp"
#include "firmware/rig/exo_geometry.hpp"
#include "firmware/rig/rig.hpp"
#include "tests/support/generated_doc.hpp"
#include "tests/support/sim_app.hpp"

using namespace exo;
using namespace exo::app;

namespace {

// A sensor-level fault: applied to the tick's sensors after the read tasks, before supervise.
using Inject = std::function<void(SensorFrame&)>;

// A host on the link (the heartbeat cells): a socketpair carrying struct can_frame in place of
// SocketCAN, the host's heartbeat (node 127, operational) every 100 ms while `speaking`.
struct Host {
  int peer = -1;
  link::SocketCanTransport can;
  bool speaking = true;
  Host() {
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv) != 0) return;
    peer = sv[1];
    const link::CanFilter f[3] = {{0x000, 0x7FF}, {1, 0x07F}, {0x77F, 0x7FF}};
    if (can.adopt(sv[0], f, 3) != Status::kOk) peer = -1;
  }
  ~Host() {
    can.close();
    if (peer >= 0) ::close(peer);
  }
  void tick(std::uint64_t k) {
    can_frame f{};
    while (::recv(peer, &f, sizeof f, MSG_DONTWAIT) == static_cast<ssize_t>(sizeof f)) {}  // what the node sends
    if (!speaking || k % 100 != 0) return;
    f = can_frame{};
    f.can_id = 0x77F;
    f.can_dlc = 1;
    f.data[0] = 0x05;
    (void)::write(peer, &f, sizeof f);
  }
};

struct Rig {
  std::unique_ptr<App> a = std::make_unique<App>();
  std::unique_ptr<Host> host;
  std::uint64_t k = 0;

  explicit Rig(const char* scenario, bool with_host = false) {
    ok = exo::test::open_on_sim(*a, scenario);
    if (ok && with_host) {
      host = std::make_unique<Host>();
      ok = host->peer >= 0;
      link::LinkSpec spec;
      spec.kind = link::LinkSpec::Kind::kCan;
      if (ok) a->link.attach(host->can, spec);
    }
  }
  bool ok = false;

  // One tick as the executive runs it, with `inject` applied where a faulty sensor would show
  // and `drive` where a faulty controller's command would (after the control tasks, before
  // supervise).
  void tick(const Inject& inject = {}, const std::function<void(ActuatorFrame&)>& drive = {}) {
    const exec::TickInfo info{k, k * 1'000'000ull, k * 1'000'000ull};
    on_tick_start(*a, info);
    tasks(inject, drive);
    on_idle(*a, 1'000'000);
  }
  // The due tasks of the tick on_tick_start began (its slot), in table order; after_task (if
  // set) after each one (IrregularTicks: the task's time on its clock).
  void tasks(const Inject& inject = {}, const std::function<void(ActuatorFrame&)>& drive = {}) {
    for (const auto& t : kTaskTable) {
      if (!t.due(a->tick.slot)) continue;
      if (inject && std::string_view(t.name) == "estimate") inject(a->sensors);  // after read_exo/read_puma
      if (drive && std::string_view(t.name) == "supervise") drive(a->actuators);
      if (host && std::string_view(t.name) == "link") {
        // The link task's body on the virtual clock (the image gives it the wall clock).
        host->tick(k);
        run_link(*a, k * 1'000'000ull);
        continue;
      }
      t.fn(*a);
      if (after_task) after_task();
    }
    ++k;
  }
  std::function<void()> after_task{};
  // Ticks until SAFE_STOP or `max` ticks; returns the ticks it took (max + 1: never).
  std::uint32_t until_latched(std::uint32_t max, const Inject& inject) {
    for (std::uint32_t n = 1; n <= max + 5; ++n) {
      tick(inject);
      if (a->supervisor.safe_stop()) return n;
    }
    return max + 6;
  }
  void settle_active(std::uint32_t ticks) {
    if (a->supervisor.state() == SupervisorState::kReady) a->supervisor.activate();
    for (std::uint32_t i = 0; i < ticks; ++i) tick();
  }
};

// The outputs SAFE_STOP writes on the tick it latched: what the cards hold now.
void expect_safe_outputs(const App& a) {
  EXPECT_EQ(a.actuators.coil_current_a, 0.0);
  EXPECT_EQ(a.actuators.exo_torque_nm[0], 0.0);
  EXPECT_EQ(a.actuators.exo_torque_nm[1], 0.0);
}

constexpr const char* kScenario = "scenarios/haptics_wall_stable.toml";

// The coil current mismatch detector's threshold against the nominal worst case: haptics_coil_limit
// ramps the command into its 5 A saturation, and the monitor follows it within 0.3 A + 5 % on every
// tick of the 4 s run. The run ends, as its [expect] says, with the finger through the wall (PSD out
// of range) and no coil current mismatch, before or after that latch.
TEST(FaultTable, CoilAtItsLimitIsNoCurrentMismatch) {
  Rig r("scenarios/haptics_coil_limit.toml");
  ASSERT_TRUE(r.ok);
  r.settle_active(0);
  double max_cmd_a = 0.0;
  for (int i = 0; i < 4000; ++i) {
    r.tick();
    max_cmd_a = std::max(max_cmd_a, std::fabs(r.a->actuators.coil_current_a));
  }
  EXPECT_FALSE(r.a->supervisor.faults().has(Fault::kCoilCurrent));
  EXPECT_EQ(r.a->supervisor.first_cause(), Fault::kPsdOutOfRange) << to_string(r.a->supervisor.first_cause());
  EXPECT_GT(max_cmd_a, 4.9) << "the scenario reaches the coil's 5 A limit";
}

// The executive's overrun reports: a streak of --overrun-streak (10) latches kOverrunStreak, a
// single tick more than 5 ms late latches kStall at once; both again after the reset. The
// overrun's safe outputs keep the PUMA holding (torque and power on), never zero.
TEST(FaultTable, OverrunStreakAndStallLatchAgainAfterTheReset) {
  Rig r(kScenario);
  ASSERT_TRUE(r.ok);
  r.settle_active(200);
  ASSERT_EQ(r.a->supervisor.state(), SupervisorState::kActive);
  for (int round = 0; round < 2; ++round) {
    for (std::uint32_t streak = 1; streak < 10; ++streak) {
      on_overrun(*r.a, {streak, 1'000'000, 1});
      ASSERT_FALSE(r.a->supervisor.safe_stop()) << streak;
    }
    on_overrun(*r.a, {10, 1'000'000, 1});
    EXPECT_EQ(r.a->supervisor.first_cause(), Fault::kOverrunStreak);
    expect_safe_outputs(*r.a);
    EXPECT_TRUE(r.a->actuators.arm_power_enable);
    double hold_nm = 0.0;
    for (double t : r.a->actuators.puma_torque_nm) hold_nm += t * t;
    EXPECT_GT(hold_nm, 1.0) << "the PUMA keeps its hold torque on an overrun";
    ASSERT_TRUE(r.a->supervisor.clear_and_ready());
    r.settle_active(20);

    on_overrun(*r.a, {1, 5'000'000, 5});  // at the bound: no stall
    EXPECT_FALSE(r.a->supervisor.safe_stop());
    on_overrun(*r.a, {1, 5'000'001, 5});  // over it: one tick is enough
    EXPECT_EQ(r.a->supervisor.first_cause(), Fault::kStall);
    expect_safe_outputs(*r.a);
    EXPECT_TRUE(r.a->actuators.arm_power_enable);
    ASSERT_TRUE(r.a->supervisor.clear_and_ready());
    r.settle_active(20);
    ASSERT_EQ(r.a->supervisor.state(), SupervisorState::kActive);
  }
  EXPECT_EQ(r.a->supervisor.latch_count(), 4u);
}

// A single 10 ms overrun through the real executive on the virtual clock: the stall latches.
TEST(FaultTable, ASingle10msOverrunOnTheVirtualClockLatchesTheStall) {
  auto a = std::make_unique<App>();
  ASSERT_TRUE(exo::test::open_on_sim(*a, kScenario));
  exec::VirtualClock clk;
  static exec::VirtualClock* g_clk = nullptr;
  static std::uint64_t g_stall_ns = 0;
  g_clk = &clk;
  // The image's task table with one extra task that takes g_stall_ns on the virtual clock.
  static const exec::Task<App> table[] = {
      {"work", [](App& app) {
         for (const auto& t : kTaskTable)
           if (t.due(app.tick.slot)) t.fn(app);
         if (g_stall_ns) g_clk->advance_ns(g_stall_ns);
         g_stall_ns = 0;
       },
       1, 0, 1000}};
  exec::Executive<App, 1> ex(table, clk, clk, exec::ExecConfig{}, {&on_tick_start, &on_overrun, &on_idle});
  ex.start();
  a->supervisor.activate();
  for (int i = 0; i < 200; ++i) ex.run_one(*a);
  ASSERT_EQ(a->supervisor.state(), SupervisorState::kActive);
  g_stall_ns = 10'000'000;
  ex.run_one(*a);
  EXPECT_EQ(ex.counters().overruns, 1u);
  EXPECT_EQ(a->supervisor.first_cause(), Fault::kStall);
  expect_safe_outputs(*a);
  EXPECT_TRUE(a->actuators.arm_power_enable);
}


// ---------------------------------------------------------------------------------- the matrix
// Every fault the sim can inject (the plant's FaultSpec kinds at the card level, or the sensor or
// command a failed part would give) in every supervisor state it can occur in. Per cell, twice
// (the second after the reset): the cause latches within this injection's budget (its detector's
// condition, never over the table row's), first cause the right one; the outputs written on the
// latch tick are safe; the EMCY names the fault with the table's code and register bits, and
// 0x1001 says the same; the reset sends "error reset" and 0x1001 reads 0; the node returns to the
// state and stays there for 100 ticks with the fault gone.

struct MatrixCase {
  const char* injection;  // what fails, as docs/safety.md's matrix shows it
  Fault cause;
  std::uint32_t budget_ms;  // this injection's own budget: its detector's condition (<= the row's)
  bool in_ready;            // watched in READY (every case occurs in ACTIVE)
  std::function<void(Rig&, std::uint32_t)> on{};  // before each tick while the fault is on (n: ticks since onset)
  Inject inject{};
  std::function<void(ActuatorFrame&)> drive{};
  std::function<void(Rig&)> recover{};  // what the operator does before the reset (beyond removing the fault)
  bool with_host = false;               // a host on the link, speaking until the fault
  bool in_active = true;                // watched in ACTIVE (false: docs/safety.md says why not)
};

struct MatrixResult {
  const MatrixCase* c;
  SupervisorState state;
  std::uint32_t n[2];  // onset to latch [ticks = ms], first and after the reset
};

sim::Plant& plant(Rig& r) { return r.a->platform.plant(); }
// A plant fault from now on (duration 0: until stop_plant_faults), on the first tick only.
std::function<void(Rig&, std::uint32_t)> plant_fault(sim::FaultSpec f) {
  return [f](Rig& r, std::uint32_t n) mutable {
    if (n != 0) return;
    sim::Plant& p = plant(r);
    f.t_s = p.time_s();
    p.faults[p.fault_count++] = f;
  };
}
sim::FaultSpec spec(sim::InjectedFault kind, sim::Card card = sim::Card::kNone, unsigned channel = 0,
                    std::int32_t counts = 0, double duration_s = 0.0) {
  sim::FaultSpec f{};
  f.kind = kind;
  f.card = card;
  f.channel = channel;
  f.counts = counts;
  f.duration_s = duration_s;
  return f;
}

// A slip of PUMA joint j twice what its response bound allows over one 3 ms period at the
// current pose (the bound differs by joint: the wrist's inertia is small).
std::function<void(Rig&, std::uint32_t)> puma_slip(unsigned j) {
  return [j](Rig& r, std::uint32_t n) {
    if (n != 0) return;
    namespace cp = control::puma;
    const cp::Vec6 q = Eigen::Map<const cp::Vec6>(r.a->sensors.puma_q_rad.data());
    const cp::Vec6 tau = Eigen::Map<const cp::Vec6>(rig::kPumaTorqueLimitNm.data()) + cp::abbrev_gravity(q).cwiseAbs();
    const double qdd_max = 2.0 * (cp::abbrev_mass_matrix(q).inverse().cwiseAbs() * tau)[j];
    const double rpc = std::fabs(rig::kPumaRadPerCount[j]);
    const double dv_bound = qdd_max * 3e-3 + kPumaResponseCounts * rpc * (2.0 / 3e-3);
    const auto counts = static_cast<std::int32_t>(std::ceil(2.0 * dv_bound * 3e-3 / rpc));
    plant_fault(spec(sim::InjectedFault::kEncoderGlitch, sim::Card::kTrc, j, counts))(r, 0);
  };
}

// ---- PUMA torque residual cells (fault 15's residual, firmware/app/puma_watch.cpp) ----
// The controller's command for PUMA joint j departs from what the joint gets by 1.5 times the
// residual's threshold: the hold or the admittance output (PumaApp::last, written every period)
// plus that much, as a hand pushing the arm would make it. The residual then crosses the threshold
// ln 3 / K_O = 55 ms after the onset, plus up to two 3 ms readings.
struct PumaDrive {
  App* app = nullptr;
  unsigned joint = 0;
  double frozen_rad = 0.0;
};
constexpr std::uint32_t kResidualBudgetMs = 70;
double residual_offset_nm(unsigned j) { return 1.5 * kPumaResidualNm[j]; }
std::function<void(Rig&, std::uint32_t)> puma_drive_on(const std::shared_ptr<PumaDrive>& d, const std::function<void(Rig&, std::uint32_t)>& then) {
  return [d, then](Rig& r, std::uint32_t n) {
    d->app = r.a.get();
    if (n == 0) d->frozen_rad = r.a->sensors.puma_q_rad[d->joint];
    if (then) then(r, n);
  };
}
std::function<void(ActuatorFrame&)> puma_drive(const std::shared_ptr<PumaDrive>& d) {
  return [d](ActuatorFrame& a) {
    if (d->app) a.puma_torque_nm[d->joint] = d->app->puma.last.tau_nm[d->joint] + residual_offset_nm(d->joint);
  };
}
// PUMA joint j's DAC drops every write (holds its last value) while the command departs from it.
MatrixCase puma_dac_ignored(unsigned j) {
  auto d = std::make_shared<PumaDrive>();
  d->joint = j;
  static char names[6][80];
  std::snprintf(names[j], sizeof names[j], "PUMA DAC %u ignored, its command 1.5x the residual threshold off", j);
  return {names[j], Fault::kPumaResponse, kResidualBudgetMs, true,
          puma_drive_on(d, plant_fault(spec(sim::InjectedFault::kDacIgnored, sim::Card::kTrc, j))), {}, puma_drive(d)};
}
// PUMA encoder j frozen (reads its onset value) while the joint is driven by 1.5x the threshold.
// Not driven (the arm at rest, nothing commanded to move it) a frozen encoder reads what the joint
// does and no detector can tell: no cell. In ACTIVE the controller takes the drive back: the arm
// turns into the hand, the admittance follows the hand's reaction (the F/T) and the computed
// torque, seeing no motion on the frozen joint, drives against it. Encoder 0 so (the drive alone)
// came to rest 23 mrad (33 mV of its pot) from the frozen reading, the residual at 37 of its 50 N m:
// caught by neither the residual nor the pot check (60 mV). So its cell also has the hand walk the
// grip 50 mm about the base axis in 0.1 s from the onset (back again in the second round); the
// residual then latches (the hand's push on a joint the controller cannot see move) before the
// joint has turned past the pot's tolerance. Encoders 1 and 2 latch in 160-171 ms (kFrozenBudgetMs).
constexpr std::uint32_t kFrozenBudgetMs = 200;
std::function<void(Rig&, std::uint32_t)> hand_walks_about_the_base() {
  return [](Rig& r, std::uint32_t n) {
    if (n != 0) return;
    sim::Plant& p = plant(r);
    const control::puma::Vec3 tool = r.a->puma.tool_pos_m;
    const double rho = std::hypot(tool.x(), tool.y());
    const double t = p.time_s();
    const auto h0 = p.hand_intent.value(t);
    const bool back = std::hypot(h0[0], h0[1]) > 0.025;
    const double ux = rho > 0.05 ? -tool.y() / rho : 0.0, uy = rho > 0.05 ? tool.x() / rho : 1.0;
    p.hand_intent.clear();
    (void)p.hand_intent.add({t, h0, false});
    (void)p.hand_intent.add({t + 0.1, back ? std::array<double, 3>{0.0, 0.0, h0[2]}
                                           : std::array<double, 3>{h0[0] + 0.05 * ux, h0[1] + 0.05 * uy, h0[2]},
                             false});
  };
}
MatrixCase puma_encoder_frozen(unsigned j) {
  auto d = std::make_shared<PumaDrive>();
  d->joint = j;
  static char names[6][128];
  if (j == 0)
    std::snprintf(names[j], sizeof names[j], "PUMA encoder %u frozen, the joint driven 1.5x the residual threshold, the hand 50 mm about the base", j);
  else
    std::snprintf(names[j], sizeof names[j], "PUMA encoder %u frozen, the joint driven 1.5x the residual threshold", j);
  return {names[j], Fault::kPumaResponse, kFrozenBudgetMs, true, puma_drive_on(d, j == 0 ? hand_walks_about_the_base() : nullptr),
          [d](SensorFrame& s) { s.puma_q_rad[d->joint] = d->frozen_rad; }, puma_drive(d)};
}
// ---- PUMA encoder against its pot (fault 15's pot check, puma_watch.cpp) ----
// The card's counter for joint j frozen (the plant's encoder_frozen: its pot still reads the
// joint) while the joint is turned 0.1 rad in 0.1 s from the onset by an outside hand (the test
// sets the arm's angle, back again in the second round), nothing commanded: the encoder shows no
// motion and the controller's torques stay what they were, so no model-based check sees it. The
// pot's reading passes the tolerance (kPumaPotToleranceV over its volts per radian, 26-70 mrad by
// joint) 26-70 ms in; then kPumaPotReadings readings of the joint, each 18 ms apart. Measured: in
// READY every joint by its pot (63-120 ms); in ACTIVE joints 3-5 by the pot (63-120 ms), joints 0-2
// by the torque residual first (62-81 ms: the grip leaves the hand, the F/T sees its spring and the
// admittance drives a joint whose encoder shows no motion). Without the pot check (no-pot-check)
// the READY cells and the ACTIVE wrist cells never latch.
std::function<void(Rig&, std::uint32_t)> puma_turned_by_hand(unsigned j) {
  auto q0 = std::make_shared<double>(0.0);
  auto sign = std::make_shared<double>(1.0);
  return [j, q0, sign](Rig& r, std::uint32_t n) {
    sim::Plant& p = plant(r);
    if (n == 0) {
      plant_fault(spec(sim::InjectedFault::kEncoderFrozen, sim::Card::kTrc, j))(r, 0);
      *q0 = p.puma.s.q_rad[j];
      *sign = *q0 + 0.1 < rig::kPumaJointMaxRad[j] - 0.2 ? 1.0 : -1.0;
    }
    // From the tick after the onset: the counter freezes at the joint's onset angle.
    p.puma.s.q_rad[j] = *q0 + *sign * 0.1 * std::min(1.0, n / 100.0);
    p.puma.s.qd_radps[j] = 0.0;
  };
}
MatrixCase puma_pot_disagrees(unsigned j) {
  static char names[6][112];
  std::snprintf(names[j], sizeof names[j], "PUMA encoder %u frozen (its counter), the joint turned 0.1 rad by hand", j);
  return {names[j], Fault::kPumaResponse, kFrozenBudgetMs, true, puma_turned_by_hand(j)};
}
// The TRC004's ADC never converting (the emulator's adc_stuck: every pot conversion times out
// after the driver's kAdcPolls): a counted read error on each PUMA read, a driver error on the
// third in a row (7-9 ms).
MatrixCase puma_pot_adc_stuck() {
  return {"TRC004 ADC never converts (the PUMA pots)", Fault::kDriverError, 9, true,
          [](Rig& r, std::uint32_t) { r.a->platform.bus().trc.adc_stuck = true; }, {}, {},
          [](Rig& r) { r.a->platform.bus().trc.adc_stuck = false; }};
}
// The residual's thresholds against every shipped scenario that injects no fault and needs no
// image option (in process, each for its duration, up to a latch its [expect] names): the largest
// |r| per joint stays under half its threshold, and no run latches "PUMA response" (docs/safety.md
// has the figures; the image prints the same peaks at exit).
TEST(FaultTable, NoNominalScenarioNearsThePumaResidualThresholds) {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator("scenarios")) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".toml" || name.rfind("fault_", 0) == 0) continue;
    std::FILE* f = std::fopen(e.path().string().c_str(), "r");
    ASSERT_NE(f, nullptr);
    std::string text(1 << 16, '\0');
    text.resize(std::fread(text.data(), 1, text.size(), f));
    std::fclose(f);
    if (text.find("image_args") == std::string::npos) files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  EXPECT_GE(files.size(), 20u);
  control::puma::Vec6 peak = control::puma::Vec6::Zero(), pot_peak = control::puma::Vec6::Zero();
  for (const std::string& f : files) {
    Rig r(f.c_str());
    ASSERT_TRUE(r.ok) << f;
    const auto n = static_cast<std::uint32_t>(r.a->platform.default_duration_s() * 1000.0);
    for (std::uint32_t i = 0; i < n && !r.a->supervisor.safe_stop(); ++i) r.tick();
    EXPECT_FALSE(r.a->supervisor.faults().has(Fault::kPumaResponse)) << f;
    for (unsigned j = 0; j < 6; ++j) {
      EXPECT_LT(r.a->puma.residual.peak_nm[j], 0.5 * kPumaResidualNm[j]) << f << ", joint " << j + 1;
      peak[j] = std::max(peak[j], r.a->puma.residual.peak_nm[j]);
      // The encoder against its pot (docs/safety.md): under half the tolerance.
      EXPECT_LT(r.a->puma.pot.peak_v[j], 0.5 * kPumaPotToleranceV) << f << ", joint " << j + 1;
      pot_peak[j] = std::max(pot_peak[j], r.a->puma.pot.peak_v[j]);
    }
    EXPECT_EQ(r.a->puma.pot.mismatches.n, 0u) << f;
  }
  std::printf("largest |pot - encoder| per joint: %.1f %.1f %.1f %.1f %.1f %.1f mV\n", 1e3 * pot_peak[0],
              1e3 * pot_peak[1], 1e3 * pot_peak[2], 1e3 * pot_peak[3], 1e3 * pot_peak[4], 1e3 * pot_peak[5]);
  std::printf("largest torque residual per joint: %.2f %.2f %.2f %.2f %.2f %.2f N m\n", peak[0], peak[1], peak[2],
              peak[3], peak[4], peak[5]);
}
// ---- end of the PUMA torque residual cells ----

std::function<void(Rig&, std::uint32_t)> overruns(std::uint64_t late_ns) {
  return [late_ns](Rig& r, std::uint32_t n) { on_overrun(*r.a, {n + 1, late_ns, late_ns / 1'000'000}); };
}

const std::vector<MatrixCase>& matrix_cases() {
  using sim::Card;
  using sim::InjectedFault;
  static const std::vector<MatrixCase> cases = [] {
    std::vector<MatrixCase> v = {
      {"exoskeleton encoder 0: +400 counts for 5 ms", Fault::kExoResponse, 1, true,
       plant_fault(spec(InjectedFault::kEncoderGlitch, Card::kEnc, 0, 400, 0.005))},
      {"exoskeleton encoder 1: +400 counts for 5 ms", Fault::kExoResponse, 1, true,
       plant_fault(spec(InjectedFault::kEncoderGlitch, Card::kEnc, 1, 400, 0.005))},
      // Budget: the runaway builds up from the tracker's small push (23 ms to 6 rad/s, then 10 ticks).
      {"exoskeleton motor 0 wired reversed", Fault::kExoResponse, 100, true,
       plant_fault(spec(InjectedFault::kMotorReversed, Card::kAo, 0)), {}, {}, [](Rig& r) {
         // The leads put right, the operator brings the yoke back over the coil.
         sim::Plant& p = plant(r);
         p.exo.s.theta_rad[0] = rig::kExoHomeRad[0] + p.finger.s.pos_m / p.p.coil_radius_m;
         p.exo.s.omega_radps = {0.0, 0.0};
       }},
      {"PUMA encoder 0 slips (2x its bound)", Fault::kPumaResponse, 4, true, puma_slip(0)},
      {"PUMA encoder 1 slips (2x its bound)", Fault::kPumaResponse, 4, true, puma_slip(1)},
      {"PUMA encoder 2 slips (2x its bound)", Fault::kPumaResponse, 4, true, puma_slip(2)},
      {"PUMA encoder 3 slips (2x its bound)", Fault::kPumaResponse, 4, true, puma_slip(3)},
      {"PUMA encoder 4 slips (2x its bound)", Fault::kPumaResponse, 4, true, puma_slip(4)},
      {"PUMA encoder 5 slips (2x its bound)", Fault::kPumaResponse, 4, true, puma_slip(5)},
      {"proximal PSD at its rail", Fault::kPsdOutOfRange, 20, true,
       plant_fault(spec(InjectedFault::kPsdSaturation, Card::kNone, 0))},
      {"distal PSD at its rail", Fault::kPsdOutOfRange, 20, true,
       plant_fault(spec(InjectedFault::kPsdSaturation, Card::kNone, 1))},
      {"AT-MIO-16 never converts", Fault::kDriverError, 3, true, plant_fault(spec(InjectedFault::kAdcNoConvert))},
      {"F/T controller never ready", Fault::kFtSensor, 9, false, [](Rig& r, std::uint32_t n) {
         if (n != 0) return;
         sim::FaultSpec f = spec(InjectedFault::kFtStuck);
         f.ft_no_ready = true;
         plant_fault(f)(r, 0);
       }},
      {"F/T controller repeats one sample", Fault::kFtSensor, 69, false, plant_fault(spec(InjectedFault::kFtStuck))},
      {"arm power drops (e-stop)", Fault::kPumaPowerLost, 9, true, plant_fault(spec(InjectedFault::kArmPowerLoss))},
      {"coil monitor reads +6 A", Fault::kCoilOverCurrent, 3, true, {}, [](SensorFrame& s) { s.coil_current_a = 6.0; }},
      {"coil monitor reads -6 A", Fault::kCoilOverCurrent, 3, true, {}, [](SensorFrame& s) { s.coil_current_a = -6.0; }},
      // 1 A off: over 0.3 A + 5 % x (at most 5 A), under the over-current bound while the wall's command stays under 4.5 A
      {"coil monitor 1 A off the command", Fault::kCoilCurrent, 11, true, {}, [](SensorFrame& s) { s.coil_current_a += 1.0; }},
      {"10 overruns in a row", Fault::kOverrunStreak, 10, true, overruns(1'000'000)},
      {"one tick 5.001 ms late (a stall)", Fault::kStall, 1, true, overruns(5'001'000)},
    };
    // The PUMA torque residual's cells.
    for (unsigned j = 0; j < 6; ++j) v.push_back(puma_dac_ignored(j));
    for (unsigned j = 0; j < 6; ++j) v.push_back(puma_encoder_frozen(j));
    for (unsigned j = 0; j < 6; ++j) v.push_back(puma_pot_disagrees(j));
    v.push_back(puma_pot_adc_stuck());
    return v;
  }();
  return cases;
}


// ------------------------------------------------ the matrix: exoskeleton DACs and encoders, ADCs,
// the coil's I^2 t, the host heartbeat. A dead DAC or a frozen encoder shows only once the joint is
// to move: the finger extends 10 mm in 0.2 s from the onset (back again in the second round); a
// stuck coil monitor only once the command departs from what it shows, and the I^2 t only after
// the coil has been driven long enough: the coil command held by the cell (1 A, 5 A) with the
// finger held (the hand pressed into the wall: 20000 N/m, so the coil's push moves it 0.5 mm and
// the PSD stays in range).

// The finger (or its distal segment) moves 10 mm in 0.2 s from now: extending from home (away
// from the scene's wall 5 mm above, and from the distal joint's flexion stop 10 degrees, 5 mm,
// above home), back to home from an extended pose.
void finger_move(Rig& r, bool distal) {
  sim::Plant& p = plant(r);
  auto& script = distal ? p.distal_intent : p.finger_intent;
  const double t = p.time_s();
  const double x0 = script.value(t)[0];
  script.clear();
  (void)script.add({t, {x0}, false});
  (void)script.add({t + 0.2, {x0 < -0.005 ? x0 + 0.01 : x0 - 0.01}, false});
}
std::function<void(Rig&, std::uint32_t)> with_move(sim::FaultSpec f, bool distal) {
  return [f, distal](Rig& r, std::uint32_t n) {
    if (n != 0) return;
    plant_fault(f)(r, 0);
    finger_move(r, distal);
  };
}
// The finger's intent stays where it is from now on (the scenario's own script would press it
// into the wall at 1 s: the cells that run longer stay off it).
void finger_stays(Rig& r) {
  sim::Plant& p = plant(r);
  const double x0 = p.finger_intent.value(p.time_s())[0];
  p.finger_intent.clear();
  (void)p.finger_intent.add({p.time_s(), {x0}, false});
}
std::function<void(Rig&, std::uint32_t)> finger_held(std::function<void(Rig&, std::uint32_t)> then = {}) {
  return [then](Rig& r, std::uint32_t n) {
    if (n == 0) {
      finger_stays(r);
      plant(r).finger.p.stiffness_npm = 20000.0;
      plant(r).finger.p.damping_nspm = 20.0;
      // and the hand on the grip (the coil's reaction reaches the flange through the linkage: at
      // the scenario's 300 N/m the arm gives 31 mm to 9.4 N, and the wall comes to the finger).
      plant(r).hand.stiffness_npm = {20000.0, 20000.0, 20000.0};
      plant(r).hand.damping_nspm = {300.0, 300.0, 300.0};
    }
    if (then) then(r, n);
  };
}
// The operator brings the yokes back over the coil and the distal PSD's light (a dead motor left
// them where they were; the plant's exoskeleton state set as a hand would put it).
void yokes_over_the_finger(Rig& r) {
  sim::Plant& p = plant(r);
  p.exo.s.theta_rad[0] = rig::kExoHomeRad[0] + p.finger.s.pos_m / p.p.coil_radius_m;
  p.exo.s.theta_rad[1] = rig::kExoHomeRad[1] + p.distal.s.pos_m / p.p.distal_radius_m;
  p.exo.s.omega_radps = {0.0, 0.0};
}
std::function<void(ActuatorFrame&)> coil_command(double a) {
  return [a](ActuatorFrame& f) { f.coil_current_a = a; };
}

const std::vector<MatrixCase>& more_matrix_cases() {
  using sim::Card;
  using sim::InjectedFault;
  // Budgets. The model residual (over 0.05 N m 20 ticks) builds as the command departs from what
  // the joint gets: the 10 mm flexion reaches it within 100 ms. A stuck PSD: 100 repeats of one
  // reading after the first stuck one. The coil monitor stuck while the command steps 1 A away:
  // the mismatch's 10 ticks and the latch tick. I^2 t at the 5 A clamp from cold: 42 A^2 s /
  // (5^2 - 2^2) A^2 = 2000 ticks, at 4.99 A (the DAC's step and the monitor's noise under the
  // clamp) 2010 (after the reset the coil is still warm: sooner).
  // The heartbeat: its 500 ms timeout from the last heartbeat (at most 100 ms before the onset)
  // and the latch tick.
  static const std::vector<MatrixCase> cases = {
      {"exoskeleton motor 0 DAC dead (holds its last value), the finger moving", Fault::kExoResponse, 100, true,
       with_move(spec(InjectedFault::kDacIgnored, Card::kAo, rig::kAoExoMotor[0]), false), {}, {}, yokes_over_the_finger},
      {"exoskeleton motor 1 DAC dead (holds its last value), the finger moving", Fault::kExoResponse, 100, true,
       with_move(spec(InjectedFault::kDacIgnored, Card::kAo, rig::kAoExoMotor[1]), true), {}, {}, yokes_over_the_finger},
      {"exoskeleton encoder 0 frozen, the finger moving", Fault::kExoResponse, 100, true,
       with_move(spec(InjectedFault::kEncoderFrozen, Card::kEnc, 0), false)},
      {"exoskeleton encoder 1 frozen, the finger moving", Fault::kExoResponse, 100, true,
       with_move(spec(InjectedFault::kEncoderFrozen, Card::kEnc, 1), true)},
      {"proximal PSD input stuck (AT-MIO-16 channel 0)", Fault::kPsdOutOfRange, 101, true,
       plant_fault(spec(InjectedFault::kAdcStuck, Card::kMio, rig::kMioPsd[0]))},
      {"distal PSD input stuck (AT-MIO-16 channel 1)", Fault::kPsdOutOfRange, 101, true,
       plant_fault(spec(InjectedFault::kAdcStuck, Card::kMio, rig::kMioPsd[1]))},
      {"coil monitor input stuck (AT-MIO-16 channel 2), the command 1 A", Fault::kCoilCurrent, 11, true,
       finger_held(plant_fault(spec(InjectedFault::kAdcStuck, Card::kMio, rig::kMioCoilMonitor))), {}, coil_command(1.0)},
      {"coil driven at its 5 A clamp (I^2 t)", Fault::kCoilI2t, 2010, true, finger_held(), {}, coil_command(5.0)},
      {"host heartbeat stops (the host spoke, then silence)", Fault::kHeartbeatLost, 501, true,
       [](Rig& r, std::uint32_t n) {
         if (n != 0) return;
         finger_stays(r);
         r.host->speaking = false;
       },
       {}, {}, [](Rig& r) { r.host->speaking = true; }, true},
  };
  return cases;
}

// The EMCYs the link task would send after this tick (the same EmcyReporter, fed the same bits).
std::vector<link::Emcy> emcys_now(Rig& r, link::EmcyReporter& rep) {
  link::CanFrame frames[4];
  const Fault first = r.a->supervisor.first_cause();
  const unsigned k = rep.on_faults(r.a->supervisor.faults().bits, first == Fault::kCount ? 0xFF : static_cast<std::uint8_t>(first),
                                   static_cast<std::uint8_t>(r.a->supervisor.state()), 1, frames, 4);
  std::vector<link::Emcy> out;
  for (unsigned i = 0; i < k; ++i) {
    link::Emcy e;
    if (link::decode(frames[i], e)) out.push_back(e);
  }
  return out;
}

void enter(Rig& r, SupervisorState st, std::uint32_t ticks) {
  if (st == SupervisorState::kActive) r.a->supervisor.activate();
  for (std::uint32_t i = 0; i < ticks; ++i) r.tick();
  if (st == SupervisorState::kReady) r.a->supervisor.deactivate();
  for (std::uint32_t i = 0; i < 20; ++i) r.tick();
}

MatrixResult run_cell(const MatrixCase& c, SupervisorState st) {
  MatrixResult res{&c, st, {0, 0}};
  const std::string where = std::string(c.injection) + " in " + to_string(st);
  Rig r(kScenario, c.with_host);
  EXPECT_TRUE(r.ok) << where;
  if (!r.ok) return res;
  const std::size_t plant_faults = plant(r).fault_count;
  link::EmcyReporter rep;
  enter(r, st, 200);
  EXPECT_EQ(r.a->supervisor.state(), st) << where;
  (void)emcys_now(r, rep);
  const FaultInfo& row = fault_info(c.cause);
  EXPECT_LE(c.budget_ms, row.budget_ms) << where;
  for (int round = 0; round < 2; ++round) {
    std::uint32_t n = 0;
    while (n < c.budget_ms + 50 && !r.a->supervisor.safe_stop()) {
      if (c.on) c.on(r, n);
      if (!r.a->supervisor.safe_stop()) r.tick(c.inject, c.drive);
      ++n;
    }
    res.n[round] = n;
    EXPECT_LE(n, c.budget_ms) << where << ", round " << round;
    EXPECT_EQ(r.a->supervisor.first_cause(), c.cause) << where << ", round " << round << ": "
                                                     << to_string(r.a->supervisor.first_cause());
    // The outputs written on the latch tick.
    expect_safe_outputs(*r.a);
    double hold_nm2 = 0.0;
    for (double t : r.a->actuators.puma_torque_nm) hold_nm2 += t * t;
    if (row.puma == PumaStop::kBrake) {
      EXPECT_FALSE(r.a->actuators.arm_power_enable) << where << ": braked";
      EXPECT_EQ(hold_nm2, 0.0) << where;
    } else {
      EXPECT_TRUE(r.a->actuators.arm_power_enable) << where << ": the PUMA held";
      EXPECT_GT(hold_nm2, 1.0) << where << ": with its hold torque";
    }
    // The EMCY of the newly latched fault, and 0x1001.
    const std::vector<link::Emcy> em = emcys_now(r, rep);
    EXPECT_FALSE(em.empty()) << where;
    if (em.empty()) return res;
    EXPECT_EQ(em[0].kind, static_cast<std::uint8_t>(c.cause)) << where;
    EXPECT_EQ(em[0].code, row.emcy_code) << where;
    EXPECT_EQ(em[0].error_register & row.error_register, row.error_register) << where;
    EXPECT_EQ(r.a->link.error_register(), em.back().error_register) << where << ": 0x1001 and the EMCY agree";
    // The fault goes away, SAFE_STOP stays until the reset; the reset clears it.
    plant(r).fault_count = plant_faults;
    if (c.recover) c.recover(r);
    for (int i = 0; i < 30; ++i) r.tick();
    EXPECT_TRUE(r.a->supervisor.safe_stop()) << where;
    EXPECT_TRUE(r.a->supervisor.clear_and_ready()) << where;
    r.tick();
    const std::vector<link::Emcy> reset = emcys_now(r, rep);
    EXPECT_FALSE(reset.empty()) << where;
    if (reset.empty()) return res;
    EXPECT_EQ(reset.back().kind, link::kEmcyKindReset) << where;
    EXPECT_EQ(reset.back().code, 0u) << where;
    EXPECT_EQ(r.a->link.error_register(), 0u) << where;
    enter(r, st, 100);
    EXPECT_EQ(r.a->supervisor.state(), st) << where << ", after the reset: " << to_string(r.a->supervisor.first_cause());
  }
  EXPECT_EQ(r.a->supervisor.latch_count(), 2u) << where;
  return res;
}

const std::vector<MatrixResult>& matrix_results() {
  static const std::vector<MatrixResult> results = [] {
    std::vector<MatrixResult> v;
    for (const auto* cases : {&matrix_cases(), &more_matrix_cases()})
      for (const MatrixCase& c : *cases) {
        if (c.in_ready) v.push_back(run_cell(c, SupervisorState::kReady));
        if (c.in_active) v.push_back(run_cell(c, SupervisorState::kActive));
      }
    return v;
  }();
  return results;
}


// I^2 t is not in the matrix: 5 A for the 2 s it takes from cold pushes the finger out of the PSD
// first. On the monitor alone: from cold at 5 A, 42 A^2 s / (5^2 - 2^2) A^2 = 2000 ticks; cleared
// while still over its limit it latches again at once (a hot coil stays faulted); cleared once
// cooled below the limit, it stays clear until heated again.
TEST(FaultMatrix, CoilI2tLatchesAgainAfterTheReset) {
  SafetyMonitor m;
  m.configure(SafetyLimits{});
  Supervisor sup;
  sup.init_done();
  SensorFrame s;
  ActuatorFrame a;
  const std::array<double, 2> g = exo::control::exo_gravity(exo::rig::kExoGeometry, s.exo_theta_rad[0], s.exo_theta_rad[1]);
  s.coil_current_a = 5.0;
  a.coil_current_a = 5.0;
  m.note_written(a);
  std::uint32_t n = 0;
  while (!sup.safe_stop() && n < 3000) {
    m.check(s, a, false, sup, g);
    ++n;
  }
  EXPECT_EQ(sup.first_cause(), Fault::kCoilI2t);
  EXPECT_NEAR(n, 2000.0, 2.0);
  ASSERT_TRUE(sup.clear_and_ready());
  m.check(s, a, false, sup, g);  // still hot, still driven: again at once
  EXPECT_EQ(sup.first_cause(), Fault::kCoilI2t);
  s.coil_current_a = a.coil_current_a = 0.0;
  m.note_written(a);
  for (int i = 0; i < 100; ++i) m.check(s, a, false, sup, g);  // cools 4 A^2 s/s for 0.1 s
  ASSERT_TRUE(sup.clear_and_ready());
  for (int i = 0; i < 100; ++i) m.check(s, a, false, sup, g);
  EXPECT_FALSE(sup.safe_stop()) << "cooled: the clear holds";
  s.coil_current_a = a.coil_current_a = 5.0;
  m.note_written(a);
  n = 0;
  while (!sup.safe_stop() && n < 3000) {
    m.check(s, a, false, sup, g);
    ++n;
  }
  EXPECT_EQ(sup.first_cause(), Fault::kCoilI2t);
  EXPECT_LT(n, 100u) << "heated again from just below the limit";
  EXPECT_EQ(sup.latch_count(), 3u);
}

TEST(FaultMatrix, EveryInjectionInEveryState) {
  const auto& v = matrix_results();
  EXPECT_EQ(v.size(), 52u + 18u + 24u) << "27 + 9 + 12 injections, in READY and ACTIVE but the two F/T ones (the F/T is "
                                          "read only ACTIVE)";
}

// The drive model and the tracker take eq. 2.4-2.5 from the estimate task, which evaluates it
// again only when the measured joints moved, and each joint's trigonometry only when that joint
// moved (App::exo_gravity, control::ExoGravityMemo; 863dd68): on every tick it is exo_gravity of
// that tick's joints, bit for bit, when only one joint moved (by 0.1 mrad, under one encoder
// count, or by one ulp) and when the joints return to the previous tick's angles.
TEST(FaultTable, TheTicksExoGravityIsThatOfItsMeasuredJoints) {
  Rig r(kScenario);
  ASSERT_TRUE(r.ok);
  std::array<double, 2> prev{};
  for (std::uint32_t n = 0; n < 600; ++n) {
    const Inject move = [&](SensorFrame& s) {
      switch (n % 5) {
        case 1: s.exo_theta_rad[1] += 1e-4; break;
        case 2: s.exo_theta_rad[0] += 1e-4; break;
        case 3: s.exo_theta_rad = prev; break;
        case 4: s.exo_theta_rad[n % 2] = std::nextafter(s.exo_theta_rad[n % 2], 1.0); break;
        default: break;  // as read
      }
    };
    r.tick(move);
    const std::array<double, 2>& th = r.a->sensors.exo_theta_rad;
    const std::array<double, 2> want = exo::control::exo_gravity(exo::rig::kExoGeometry, th[0], th[1]);
    ASSERT_EQ(std::memcmp(r.a->exo_gravity.nm().data(), want.data(), sizeof want), 0) << n;
    prev = th;
  }
}

// Every shipped scenario that injects no fault (not named fault_*), sorted.
std::vector<std::string> nominal_scenarios() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator("scenarios")) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".toml" && name.rfind("fault_", 0) != 0) files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  EXPECT_GE(files.size(), 20u);
  return files;
}

// The thresholds of the exoskeleton's model residual and of the stuck PSD against every shipped
// scenario that injects no fault (in process, each for its duration): the largest residual while
// tracking stays under half the 0.05 N m, its longest streak over it 0, the longest run of one PSD
// reading under half the 100 ticks (docs/safety.md has the figures).
TEST(FaultTable, NoNominalScenarioNearsTheExoModelOrStuckPsdBounds) {
  const std::vector<std::string> files = nominal_scenarios();
  double model = 0.0;
  std::uint32_t repeat = 0;
  for (const std::string& f : files) {
    Rig r(f.c_str());
    ASSERT_TRUE(r.ok) << f;
    const auto n = static_cast<std::uint32_t>(r.a->platform.default_duration_s() * 1000.0);
    SafetyMonitor::ExoMargins m{};
    for (std::uint32_t i = 0; i < n && !r.a->supervisor.safe_stop(); ++i) {
      r.tick();
      m = r.a->safety.exo_margins();  // up to a latch the scenario's [expect] names
    }
    EXPECT_LT(m.model, 0.5) << f;
    EXPECT_EQ(m.model_streak, 0u) << f;
    EXPECT_LT(m.psd_repeat, 50u) << f;
    if (r.a->supervisor.safe_stop()) {
      const Fault c = r.a->supervisor.first_cause();
      EXPECT_NE(c, Fault::kExoResponse) << f;
      if (c == Fault::kPsdOutOfRange) {
        EXPECT_GT(r.a->safety.psd_out_ticks(), 0u) << f << ": a rail, not a stuck reading";
      }
    }
    model = std::max(model, m.model);
    repeat = std::max(repeat, m.psd_repeat);
  }
  std::printf("largest model residual %.3f of 0.05 N m, longest PSD repeat %u of 100 ticks\n", model, repeat);
}

// ------------------------------------------------------------------ irregular tick timing
// The real-time clock on a loaded machine, through the executive's own overrun policy: every wake
// up to 50 us late, one in 20 up to 3.5 ms late besides; a tick that ends after the next deadline
// skips the slots wholly past and the next tick runs at once. The image's tasks take 1-4 us each
// on that clock. Its readings then come from a few us (the tick after an overrun) to ~4.5 ms apart.
struct LateWakeClock final : Clock {
  std::uint64_t now = 0;
  std::mt19937_64 rng;
  explicit LateWakeClock(std::uint64_t seed) : rng(seed) {}
  std::uint64_t now_ns() override { return now; }
  void sleep_until_ns(std::uint64_t t) override {
    now = std::max(now, t) + rng() % 50'000;
    if (rng() % 20 == 0) now += rng() % 3'500'000;
  }
  void task() { now += 1'000 + rng() % 3'000; }
};

struct IrregularTicks;
IrregularTicks* g_irregular = nullptr;
void irregular_image(App&);
constexpr exec::Task<App> kIrregularTable[1] = {{"image", &irregular_image, 1, 0, 1000}};

// A Rig ticked by the executive on a LateWakeClock (one table entry: the image's due tasks, with
// the cell's inject and drive where Rig::tick applies them).
struct IrregularTicks {
  Rig& r;
  LateWakeClock clk;
  exec::Executive<App, 1> ex;
  Inject inject{};
  std::function<void(ActuatorFrame&)> drive{};
  std::uint64_t last_wake_ns = 0;
  std::uint64_t short_reads = 0, late_reads = 0;  // readings < 50 us, > 2.5 periods after the one before
  IrregularTicks(Rig& rig, std::uint64_t seed)
      : r(rig), clk(seed), ex(kIrregularTable, clk, clk, exec::ExecConfig{}, {&on_tick_start, &on_overrun, &on_idle}) {
    g_irregular = this;
    r.a->clock = &clk;
    r.after_task = [this] { clk.task(); };
    ex.start();
  }
  ~IrregularTicks() {
    r.after_task = nullptr;
    r.a->clock = nullptr;
    g_irregular = nullptr;
  }
  void tick() {
    const exec::TickInfo info = ex.run_one(*r.a);
    if (last_wake_ns != 0) {
      const std::uint64_t dt = info.wake_ns - last_wake_ns;
      short_reads += dt < 50'000;
      late_reads += dt > 2'500'000;
    }
    last_wake_ns = info.wake_ns;
  }
};
void irregular_image(App&) { g_irregular->r.tasks(g_irregular->inject, g_irregular->drive); }

// Late and irregular ticks never trip the exoskeleton's watches: every shipped scenario without a
// fault, twice (two timings), for its duration: the drive's model residual stays under half its
// threshold, the fastest tick under half the jump's bound, and no run latches "exoskeleton
// response" or "driver error" (a run may end in a latch its [expect] names, or another: the
// exoskeleton's figures are those up to it). Before SafetyLimits::exo_min_read_periods a late tick
// followed by one that runs at once restarted the model observer on a false momentum: a false
// latch. clay_dent four times: its F/T reads fail (saturated) on every PUMA read from 2.2 s, and
// the fourth timing skips slots onto three PUMA reads in a row, which latched "driver error"
// while the streak counted every read's errors (now: SensorFrame::exo_read_errors).
TEST(FaultTable, IrregularTicksNeverTripTheExoWatches) {
  const std::vector<std::string> files = nominal_scenarios();
  double model = 0.0, step = 0.0;
  std::uint64_t short_reads = 0, late_reads = 0, ticks = 0;
  for (const std::string& f : files) {
    for (std::uint64_t seed = 1; seed <= (f.find("clay_dent") != std::string::npos ? 4 : 2); ++seed) {
      Rig r(f.c_str());
      ASSERT_TRUE(r.ok) << f;
      IrregularTicks it(r, seed);
      const auto end_ns = static_cast<std::uint64_t>(r.a->platform.default_duration_s() * 1e9);
      while (it.clk.now < end_ns && !r.a->supervisor.safe_stop()) it.tick();
      const SafetyMonitor::ExoMargins& m = r.a->safety.exo_margins();
      EXPECT_LT(m.model, 0.5) << f << ", timing " << seed;
      EXPECT_EQ(m.model_streak, 0u) << f << ", timing " << seed;
      EXPECT_LT(m.step, 0.5) << f << ", timing " << seed;
      if (r.a->supervisor.safe_stop()) {
        EXPECT_NE(r.a->supervisor.first_cause(), Fault::kExoResponse) << f << ", timing " << seed;
        EXPECT_NE(r.a->supervisor.first_cause(), Fault::kDriverError) << f << ", timing " << seed;
      }
      model = std::max(model, m.model);
      step = std::max(step, m.step);
      short_reads += it.short_reads;
      late_reads += it.late_reads;
      ticks += it.ex.counters().ticks_run;
    }
  }
  // The timing did what it is for: readings microseconds apart and late ones, by the thousand.
  EXPECT_GT(short_reads, 1000u);
  EXPECT_GT(late_reads, 1000u);
  std::printf("%llu ticks, %llu readings < 50 us and %llu > 2.5 ms after the one before: largest model residual %.3f of "
              "0.05 N m, fastest tick %.3f of 30 rad/s\n",
              static_cast<unsigned long long>(ticks), static_cast<unsigned long long>(short_reads),
              static_cast<unsigned long long>(late_reads), model, step);
}

// And they still catch a reversed or dead drive and a frozen encoder: the fault matrix's
// exoskeleton drive cells (onset in READY and in ACTIVE 220 ms into the run), on the late-waking
// clock, latch "exoskeleton response" within their budget, counted in ms of that clock from the
// onset (a tick there is up to 4.5 ms long: the budgets are the matrix's, in time).
TEST(FaultMatrix, ExoDriveFaultsCaughtUnderIrregularTicks) {
  std::uint32_t cells = 0;
  for (const auto* cases : {&matrix_cases(), &more_matrix_cases()})
    for (const MatrixCase& c : *cases) {
      if (c.cause != Fault::kExoResponse || c.budget_ms < 10) continue;  // not the 1 ms encoder jumps
      for (const SupervisorState st : {SupervisorState::kReady, SupervisorState::kActive}) {
        const std::string where = std::string(c.injection) + " in " + to_string(st);
        Rig r(kScenario);
        ASSERT_TRUE(r.ok) << where;
        IrregularTicks it(r, 3 + cells);
        it.inject = c.inject;
        it.drive = c.drive;
        if (st == SupervisorState::kActive) r.a->supervisor.activate();
        while (it.clk.now < 200'000'000) it.tick();
        if (st == SupervisorState::kReady) r.a->supervisor.deactivate();  // as enter() does
        while (it.clk.now < 220'000'000) it.tick();
        ASSERT_EQ(r.a->supervisor.state(), st) << where << ": " << to_string(r.a->supervisor.first_cause());
        const std::uint64_t onset_ns = it.clk.now;
        std::uint32_t n = 0;
        while (it.clk.now - onset_ns < (c.budget_ms + 50) * 1'000'000ull && !r.a->supervisor.safe_stop()) {
          if (c.on) c.on(r, n++);
          it.tick();
        }
        const double ms = static_cast<double>(it.clk.now - onset_ns) * 1e-6;
        EXPECT_EQ(r.a->supervisor.first_cause(), Fault::kExoResponse) << where << ": " << to_string(r.a->supervisor.first_cause());
        EXPECT_LE(ms, c.budget_ms) << where;
        std::printf("%s: %.1f ms (budget %u ms), %llu short and %llu late readings\n", where.c_str(), ms, c.budget_ms,
                    static_cast<unsigned long long>(it.short_reads), static_cast<unsigned long long>(it.late_reads));
        ++cells;
      }
    }
  EXPECT_EQ(cells, 10u);  // motor 0 reversed, DAC 0 and 1 dead, encoder 0 and 1 frozen; READY and ACTIVE
}

// ------------------------------------------------------------------ a missing card, at init
// A card out of its slot (the sim's --remove-card: the region reads all ones, as an empty ISA slot
// does) is found by its probe before the executive runs: init() fails naming the card and its
// region, and the image exits 5 (firmware/app/main.cpp; the image itself: integ_sim_card_removed).
// No supervisor state is reached, so there is no EMCY, no reset: the matrix's row for it is "INIT".
struct CardResult {
  const char* card;
  bool init_ok;
  std::string said;  // the one line naming the card
};

const std::vector<CardResult>& card_results() {
  static const std::vector<CardResult> results = [] {
    std::vector<CardResult> v;
    for (const char* card : {"at_mio16", "at_ao10", "tech80_5312b", "trc004", "adac5532_ft"}) {
      auto a = std::make_unique<App>();
      std::string sc = kScenario, name = card;
      char a0[] = "img", a1[] = "--scenario", a2[] = "--remove-card";
      char* argv[] = {a0, a1, sc.data(), a2, name.data()};
      CardResult r{card, true, ""};
      if (a->platform.parse_option(5, argv, 1, stderr) != 2 || a->platform.parse_option(5, argv, 3, stderr) != 2 ||
          a->platform.open(stderr) != Status::kOk) {
        ADD_FAILURE() << card << ": the sim did not open";
        v.push_back(r);
        continue;
      }
      std::FILE* err = std::tmpfile();
      r.init_ok = init(*a, err);
      std::rewind(err);
      char line[256];
      while (std::fgets(line, sizeof line, err))
        if (std::strstr(line, "no card answers") && r.said.empty()) {
          r.said = line;
          while (!r.said.empty() && (r.said.back() == '\n' || r.said.back() == '\r')) r.said.pop_back();
        }
      std::fclose(err);
      v.push_back(r);
    }
    return v;
  }();
  return results;
}

TEST(FaultMatrix, AMissingCardEndsInitNamingIt) {
  for (const CardResult& r : card_results()) {
    EXPECT_FALSE(r.init_ok) << r.card;
    EXPECT_NE(r.said.find("no card answers"), std::string::npos) << r.card << ": " << r.said;
  }
  EXPECT_EQ(card_results().size(), 5u);
}

std::string card_matrix_md() {
  std::string t =
      "| card out of its slot | state | detected | init says | then |\n"
      "|---|---|---|---|---|\n";
  for (const CardResult& r : card_results())
    t += std::string("| ") + r.card + " | INIT | by its probe, before the executive starts | `" + r.said + "` | " +
         (r.init_ok ? "init went on (wrong)" : "init fails (the image then exits 5: integ_sim_card_removed)") + " |\n";
  return t;
}

// ------------------------------------------------------------------ link floods: nothing latches
// A flood of each input kind at 100x the nominal input (110 frames/s: 11 lines a tick) over SLCAN
// (a stream socketpair in place of the pty) into the composed image for 0.5 s, in READY and in
// ACTIVE, on the virtual clock: nothing may latch, and the outputs written every tick must be the
// same bits as a twin run's whose line is open and silent (the link cannot reach the loop). The
// real-time side (missed ticks against unflooded runs, unpinned) is integ_link_flood's.
struct FloodKind {
  const char* name;
  std::string line;  // one line, CR included
};
const std::vector<FloodKind>& flood_kinds() {
  static const std::vector<FloodKind> kinds = {
      {"junk (20 random characters of the SLCAN alphabet)", ""},
      {"over-long lines (300 characters)", std::string(300, 'A') + "\r"},
      {"valid frames with unknown ids (RPDO2, 8 bytes)", "t301800000000000000000\r"},
      {"bad lengths (RPDO1 with 5 bytes)", "t20150102030405\r"},
      {"SDO requests (upload 0x1000)", "t60184000100000000000\r"},
  };
  return kinds;
}

struct SlcanPeer {
  int peer = -1;
  std::unique_ptr<link::SlcanStreamTransport> t =
      std::make_unique<link::SlcanStreamTransport>(link::SlcanStreamTransport::Role::kDevice);
  SlcanPeer() {
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0) return;
    if (t->adopt(sv[0]) != Status::kOk) return;
    peer = sv[1];
    const int fl = ::fcntl(peer, F_GETFL);
    (void)::fcntl(peer, F_SETFL, fl | O_NONBLOCK);
    (void)::write(peer, "O\r", 2);
  }
  ~SlcanPeer() {
    t->close();
    if (peer >= 0) ::close(peer);
  }
  void drain() {
    char b[4096];
    while (::read(peer, b, sizeof b) > 0) {}
  }
};

struct FloodResult {
  const FloodKind* kind;
  SupervisorState state;
  std::uint32_t ticks = 0, lines = 0, differing_ticks = 0;
  bool latched = false;
  std::uint32_t counted = 0;  // what the transport read: frames, malformed and over-long lines
};

bool same_outputs(const ActuatorFrame& a, const ActuatorFrame& b) {
  return std::memcmp(&a.coil_current_a, &b.coil_current_a, sizeof(double)) == 0 && a.exo_torque_nm == b.exo_torque_nm &&
         a.puma_torque_nm == b.puma_torque_nm && a.arm_power_enable == b.arm_power_enable;
}

FloodResult run_flood(const FloodKind& kind, SupervisorState st) {
  FloodResult res{&kind, st};
  Rig flooded(kScenario), twin(kScenario);
  SlcanPeer fp, tp;
  EXPECT_TRUE(flooded.ok && twin.ok && fp.peer >= 0 && tp.peer >= 0) << kind.name;
  if (!(flooded.ok && twin.ok && fp.peer >= 0 && tp.peer >= 0)) return res;
  link::LinkSpec spec;
  spec.kind = link::LinkSpec::Kind::kPty;
  flooded.a->link.attach(*fp.t, spec);
  twin.a->link.attach(*tp.t, spec);
  enter(flooded, st, 200);
  enter(twin, st, 200);
  std::mt19937 rng(1);
  const char alphabet[] = "0123456789ABCDEFtTrRxyz ";
  for (std::uint32_t n = 0; n < 500; ++n) {
    std::string chunk;
    for (int i = 0; i < 11; ++i) {
      if (kind.line.empty()) {
        for (int c = 0; c < 20; ++c) chunk += alphabet[rng() % (sizeof alphabet - 1)];
        chunk += '\r';
      } else {
        chunk += kind.line;
      }
    }
    const ssize_t w = ::write(fp.peer, chunk.data(), chunk.size());  // a full line is the writer's loss
    if (w > 0) res.lines += 11u * static_cast<std::uint32_t>(w) / static_cast<std::uint32_t>(chunk.size());
    flooded.tick();
    twin.tick();
    fp.drain();
    tp.drain();
    ++res.ticks;
    if (!same_outputs(flooded.a->actuators, twin.a->actuators)) ++res.differing_ticks;
  }
  res.latched = flooded.a->supervisor.safe_stop() || flooded.a->supervisor.faults().any();
  const link::TransportCounters& c = fp.t->counters();
  res.counted = c.rx_frames + c.malformed_lines + c.overlong_lines;
  return res;
}

const std::vector<FloodResult>& flood_results() {
  static const std::vector<FloodResult> results = [] {
    std::vector<FloodResult> v;
    for (const FloodKind& k : flood_kinds())
      for (SupervisorState st : {SupervisorState::kReady, SupervisorState::kActive}) v.push_back(run_flood(k, st));
    return v;
  }();
  return results;
}

TEST(FaultMatrix, NoLinkFloodLatchesOrReachesTheOutputs) {
  for (const FloodResult& r : flood_results()) {
    const std::string where = std::string(r.kind->name) + " in " + to_string(r.state);
    EXPECT_EQ(r.ticks, 500u) << where;
    EXPECT_FALSE(r.latched) << where;
    EXPECT_EQ(r.differing_ticks, 0u) << where << ": the outputs differ from the silent line's run";
    EXPECT_GT(r.lines, 500u) << where << ": the flood got onto the line";
    EXPECT_GT(r.counted, 0u) << where << ": the link saw it";
  }
  EXPECT_EQ(flood_results().size(), 10u);
}

std::string flood_matrix_md() {
  std::string t =
      "| flood, 11 lines a tick (100x) for 500 ms | state | latched | ticks whose outputs differ from the silent line's run |\n"
      "|---|---|---|---|\n";
  for (const FloodResult& r : flood_results())
    t += std::string("| ") + r.kind->name + " | " + to_string(r.state) + " | " + (r.latched ? "yes (wrong)" : "nothing") + " | " +
         std::to_string(r.differing_ticks) + " of " + std::to_string(r.ticks) + " |\n";
  return t;
}

TEST(FaultTable, RowsAreCompleteAndCodesAreCiA301) {
  for (const FaultInfo& f : kFaultTable) {
    EXPECT_NE(std::string_view(f.name), "") << static_cast<int>(f.fault);
    EXPECT_NE(std::string_view(f.detector), "");
    EXPECT_NE(std::string_view(f.clearing), "");
    EXPECT_GT(f.budget_ms, 0u);
    EXPECT_NE(f.emcy_code, 0u) << "0x0000 is 'error reset'";
    EXPECT_TRUE(f.error_register & 0x01) << "CiA 301: the generic bit with every error";
  }
  EXPECT_EQ(fault_info(Fault::kPumaPowerLost).puma, PumaStop::kBrake);
}

// Row 15's text (firmware/core, which sees no app constant) names the PUMA glue's thresholds: it
// is docs/safety.md's table, so a changed constant must change it too.
TEST(FaultTable, PumaResponseRowNamesTheGluesThresholds) {
  const std::string_view text = fault_info(Fault::kPumaResponse).detector;
  char b[96];
  std::snprintf(b, sizeof b, "+ %g counts", kPumaResponseCounts);
  EXPECT_NE(text.find(b), std::string_view::npos) << b;
  std::snprintf(b, sizeof b, "over %g, %g, %g, %g, %g, %g N m", kPumaResidualNm[0], kPumaResidualNm[1],
                kPumaResidualNm[2], kPumaResidualNm[3], kPumaResidualNm[4], kPumaResidualNm[5]);
  EXPECT_NE(text.find(b), std::string_view::npos) << b;
  std::snprintf(b, sizeof b, "K_O %g/s", kPumaResidualGainPerS);
  EXPECT_NE(text.find(b), std::string_view::npos) << b;
  std::snprintf(b, sizeof b, "over %g mV", 1e3 * kPumaPotToleranceV);
  EXPECT_NE(text.find(b), std::string_view::npos) << b;
  std::snprintf(b, sizeof b, "on %u readings", kPumaPotReadings);
  EXPECT_NE(text.find(b), std::string_view::npos) << b;
}

// docs/safety.md's fault table, generated from kFaultTable (`make safety-doc` rewrites it; this
// test fails while the committed one is stale).
std::string hex4(unsigned v) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%04X", v);
  return b;
}
std::string reg_bits(std::uint8_t r) {
  std::string out;
  const std::pair<std::uint8_t, const char*> names[] = {{0x01, "generic"},       {0x02, "current"},
                                                        {0x04, "voltage"},       {0x08, "temperature"},
                                                        {0x10, "communication"}, {0x80, "manufacturer"}};
  for (const auto& [bit, name] : names)
    if (r & bit) out += (out.empty() ? "" : ", ") + std::string(name);
  return out;
}
std::string fault_table_md() {
  std::string t =
      "| # | fault | detector and condition | budget [ms] | EMCY | error register | SAFE_STOP: PUMA | cleared by |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const FaultInfo& f : kFaultTable) {
    t += "| " + std::to_string(static_cast<unsigned>(f.fault)) + " | " + f.name + " | " + f.detector + " | " +
         std::to_string(f.budget_ms) + " | " + hex4(f.emcy_code) + " | " + reg_bits(f.error_register) + " | " +
         (f.puma == PumaStop::kHold ? "held" : "braked") + " | " + f.clearing + " |\n";
  }
  return t;
}

std::string fault_matrix_md() {
  std::string t =
      "| fault | injection | state | budget [ms] | detected [ms] | again after the reset [ms] | EMCY, 0x1001 |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const MatrixResult& r : matrix_results()) {
    const FaultInfo& f = fault_info(r.c->cause);
    t += "| " + std::to_string(static_cast<unsigned>(f.fault)) + " " + f.name + " | " + r.c->injection + " | " +
         to_string(r.state) + " | " + std::to_string(r.c->budget_ms) + " | " + std::to_string(r.n[0]) + " | " +
         std::to_string(r.n[1]) + " | " + hex4(f.emcy_code) + ", " + reg_bits(f.error_register) + " |\n";
  }
  return t;
}

TEST(SafetyDoc, FaultTableIsFresh) {
  exo::test::check_generated_section("docs/safety.md", "fault-table", fault_table_md(), "safety-doc");
  exo::test::check_generated_section("docs/safety.md", "fault-matrix", fault_matrix_md(), "safety-doc");
  exo::test::check_generated_section("docs/safety.md", "card-matrix", card_matrix_md(), "safety-doc");
  exo::test::check_generated_section("docs/safety.md", "flood-matrix", flood_matrix_md(), "safety-doc");
}

}  // namespace
#endif
