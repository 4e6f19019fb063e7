// The fault table and its owner, through the whole image composition on the sim board: a fault
// latches its cause within the table's budget, the outputs written on the latch tick are safe (coil
// and exoskeleton at zero, the PUMA held with torque and power), the reset clears it, and the same
// fault after the reset latches again.
#include <gtest/gtest.h>

#if __has_include("emu/cards.hpp")
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>

#include "firmware/app/app.hpp"
#include "firmware/core/fault.hpp"
#include "firmware/exec/virtual_clock.hpp"
#include "tests/support/sim_app.hpp"

using namespace exo;
using namespace exo::app;

namespace {

// A sensor-level fault: applied to the tick's sensors after the read tasks, before supervise.
using Inject = std::function<void(SensorFrame&)>;

struct Rig {
  std::unique_ptr<App> a = std::make_unique<App>();
  std::uint64_t k = 0;

  explicit Rig(const char* scenario) { ok = exo::test::open_on_sim(*a, scenario); }
  bool ok = false;

  // One tick as the executive runs it, with `inject` applied where a faulty sensor would show.
  void tick(const Inject& inject = {}) {
    const exec::TickInfo info{k, k * 1'000'000ull, k * 1'000'000ull};
    on_tick_start(*a, info);
    for (const auto& t : kTaskTable) {
      if (!t.due(k)) continue;
      if (inject && std::string_view(t.name) == "estimate") inject(a->sensors);  // after read_exo/read_puma
      t.fn(*a);
    }
    on_idle(*a, 1'000'000);
    ++k;
  }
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

struct SensorCase {
  Fault cause;
  Inject inject;
};

// Sensor faults the safety monitor finds: each latches its cause within budget, in ACTIVE, outputs
// safe on that tick; reset; the same fault again latches again within budget.
TEST(FaultTable, EverySensorFaultLatchesAgainAfterTheReset) {
  const SensorCase cases[] = {
      {Fault::kCoilOverCurrent, [](SensorFrame& s) { s.coil_current_a = -6.0; }},
      {Fault::kPsdOutOfRange, [](SensorFrame& s) { s.psd_saturated[0] = true; }},
      {Fault::kDriverError, [](SensorFrame& s) { s.read_errors = 1; }},
      // An amplifier that does not follow: the monitor 1 A off the current the card drives, over
      // the 0.3 A + 5 % x (at most 5 A) = 0.55 A bound whatever the command, under the 5.5 A
      // over-current bound while the wall's command stays under 4.5 A.
      {Fault::kCoilCurrent, [](SensorFrame& s) { s.coil_current_a += 1.0; }},
  };
  for (const SensorCase& c : cases) {
    Rig r(kScenario);
    ASSERT_TRUE(r.ok);
    r.settle_active(200);
    ASSERT_EQ(r.a->supervisor.state(), SupervisorState::kActive) << to_string(r.a->supervisor.first_cause());
    const std::uint32_t budget = fault_info(c.cause).budget_ms;
    for (int round = 0; round < 2; ++round) {
      const std::uint32_t n = r.until_latched(budget, c.inject);
      EXPECT_LE(n, budget) << to_string(c.cause) << " round " << round;
      EXPECT_EQ(r.a->supervisor.first_cause(), c.cause) << round;
      expect_safe_outputs(*r.a);
      EXPECT_TRUE(r.a->actuators.arm_power_enable) << "the PUMA is held, not dropped";
      // The reset (what NMT reset node calls), a few clean ticks, ACTIVE again.
      ASSERT_TRUE(r.a->supervisor.clear_and_ready());
      r.settle_active(50);
      ASSERT_EQ(r.a->supervisor.state(), SupervisorState::kActive) << to_string(r.a->supervisor.first_cause());
    }
    EXPECT_EQ(r.a->supervisor.latch_count(), 2u) << to_string(c.cause);
  }
}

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

bool replace_between(std::string& doc, const std::string& tag, const std::string& body) {
  const std::string b = "<!-- " + tag + ":begin -->\n", e = "<!-- " + tag + ":end -->";
  const auto i = doc.find(b), j = doc.find(e);
  if (i == std::string::npos || j == std::string::npos || j < i) return false;
  doc.replace(i + b.size(), j - i - b.size(), body);
  return true;
}

TEST(SafetyDoc, FaultTableIsFresh) {
  std::ifstream in("docs/safety.md");
  ASSERT_TRUE(in) << "run from the repository root";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  std::string fresh = doc;
  ASSERT_TRUE(replace_between(fresh, "fault-table", fault_table_md())) << "docs/safety.md lacks the fault-table markers";
  if (std::getenv("EXO_REGEN_DOCS")) {
    std::ofstream("docs/safety.md") << fresh;
    return;
  }
  EXPECT_EQ(doc, fresh) << "docs/safety.md is stale: make safety-doc";
}

}  // namespace
#endif
