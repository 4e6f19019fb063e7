// The cyclic executive on the virtual clock: order, periods, phases, overruns and their reports
// (the executive latches nothing: the supervisor does, test_fault_matrix.cpp).
#include <gtest/gtest.h>

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "firmware/exec/executive.hpp"
#include "firmware/exec/virtual_clock.hpp"

namespace {

using exo::exec::Executive;
using exo::exec::ExecConfig;
using exo::exec::Task;
using exo::exec::VirtualClock;

struct Ctx {
  std::vector<std::string> log;  // tests may allocate; the firmware may not
  VirtualClock* clock = nullptr;
  std::uint64_t work_ns = 0;     // how long the "slow" task takes on the virtual clock
  std::vector<exo::exec::OverrunReport> overruns;
  std::vector<std::uint64_t> slots;
};

void a(Ctx& c) { c.log.push_back("a"); }
void b(Ctx& c) { c.log.push_back("b"); }
void c3(Ctx& c) { c.log.push_back("c3"); }
void d10(Ctx& c) { c.log.push_back("d10"); }
void e100(Ctx& c) { c.log.push_back("e100"); }
void slow(Ctx& c) { c.clock->advance_ns(c.work_ns); }
void on_overrun(Ctx& c, const exo::exec::OverrunReport& r) { c.overruns.push_back(r); }
void on_tick(Ctx& c, const exo::exec::TickInfo& t) { c.slots.push_back(t.slot); }

constexpr Task<Ctx> kTable[] = {
    {"a", &a, 1, 0, 10}, {"c3", &c3, 3, 1, 10}, {"d10", &d10, 10, 5, 10}, {"e100", &e100, 100, 7, 10}, {"b", &b, 1, 0, 10},
};
static_assert(exo::exec::table_is_valid(kTable));

TEST(Executive, RunsTasksInTableOrderAtTheirPeriodsAndPhases) {
  VirtualClock clk;
  Ctx ctx;
  ctx.clock = &clk;
  Executive<Ctx, 5> ex(kTable, clk, clk, ExecConfig{});
  ex.start();
  ex.run(ctx, 300);
  EXPECT_EQ(ex.counters().ticks_run, 300u);
  EXPECT_EQ(ex.task_stats(0).count, 300u);
  EXPECT_EQ(ex.task_stats(1).count, 100u);  // ticks 1, 4, ..., 298
  EXPECT_EQ(ex.task_stats(2).count, 30u);   // 5, 15, ..., 295
  EXPECT_EQ(ex.task_stats(3).count, 3u);    // 7, 107, 207
  EXPECT_EQ(ex.task_stats(4).count, 300u);
  // Tick 0: a b. Tick 1: a c3 b. Tick 5: a d10 b. Tick 7: a c3 e100 b.
  std::vector<std::string> want = {"a", "b", "a", "c3", "b", "a", "b", "a", "b", "a", "c3", "b",
                                   "a", "d10", "b", "a", "b", "a", "c3", "e100", "b"};
  ASSERT_GE(ctx.log.size(), want.size());
  EXPECT_EQ(std::vector<std::string>(ctx.log.begin(), ctx.log.begin() + static_cast<long>(want.size())), want);
  EXPECT_EQ(clk.now_ns(), 299u * 1'000'000u);  // the last tick started at 299 ms
}

TEST(Executive, CountsOverrunsSkipsMissedSlotsWithoutBurstAndReportsEachOverrun) {
  constexpr Task<Ctx> table[] = {{"slow", &slow, 1, 0, 500}};
  VirtualClock clk;
  Ctx ctx;
  ctx.clock = &clk;
  Executive<Ctx, 1> ex(table, clk, clk, ExecConfig{}, {&on_tick, &on_overrun});
  ex.start();
  ctx.work_ns = 2'500'000;  // 2.5 periods of work per tick
  ex.run_one(ctx);  // slot 0: 0 -> 2.5 ms; slot 1 wholly passed (missed), slot 2 runs at once
  EXPECT_EQ(ex.counters().overruns, 1u);
  EXPECT_EQ(ex.counters().missed_ticks, 1u);
  ex.run_one(ctx);  // slot 2: 2.5 -> 5.0 ms; slots 3, 4 missed
  ex.run_one(ctx);  // slot 5: 5.0 -> 7.5 ms; slot 6 missed
  EXPECT_EQ(ex.counters().overruns, 3u);
  EXPECT_EQ(ex.counters().missed_ticks, 4u);
  // Each overrun reported with its streak, lateness after its slot's end and skipped slots.
  ASSERT_EQ(ctx.overruns.size(), 3u);
  EXPECT_EQ(ctx.overruns[0].streak, 1u);
  EXPECT_EQ(ctx.overruns[0].late_ns, 1'500'000u);  // slot 0 ended at 2.5 ms, due by 1.0 ms
  EXPECT_EQ(ctx.overruns[0].missed, 1u);
  EXPECT_EQ(ctx.overruns[1].streak, 2u);
  EXPECT_EQ(ctx.overruns[1].late_ns, 2'000'000u);  // slot 2 ended at 5.0 ms, due by 3.0 ms
  EXPECT_EQ(ctx.overruns[1].missed, 2u);
  EXPECT_EQ(ctx.overruns[2].streak, 3u);
  EXPECT_EQ(ex.counters().max_late_ns, 2'000'000u);
  EXPECT_EQ(ex.wake_latency().max_ns, 500'000u);  // slot 2 was due at 2.0 ms, started at 2.5 ms

  ctx.work_ns = 0;
  ex.run_one(ctx);  // slot 7 (due 7.0, starts late at 7.5) finishes in time: streak ends
  EXPECT_EQ(ex.counters().overrun_streak, 0u);
  const std::uint64_t t_before = clk.now_ns();
  ex.run_one(ctx);  // slot 8 waits for its deadline: no burst of replayed ticks
  EXPECT_EQ(clk.now_ns(), 8'000'000u);
  EXPECT_GT(clk.now_ns(), t_before);
  EXPECT_EQ((std::vector<std::uint64_t>{0, 2, 5, 7, 8}), ctx.slots);
  EXPECT_EQ(ex.counters().ticks_run, 5u);

  ctx.work_ns = 2'500'000;  // a second streak is reported from 1 again: the executive keeps no latch
  for (int i = 0; i < 5; ++i) ex.run_one(ctx);
  ASSERT_EQ(ctx.overruns.size(), 8u);
  EXPECT_EQ(ctx.overruns[3].streak, 1u);
  EXPECT_EQ(ctx.overruns[7].streak, 5u);
}

void on_tick_logged(Ctx& c, const exo::exec::TickInfo& t) {
  c.slots.push_back(t.slot);
  c.log.push_back("tick");
}

// Across skipped slots (overruns of 1.5 to 4.2 periods) every task still runs exactly on the
// slots with slot % period == phase: the executive follows each period's phase as the slot
// moves on by one or by several.
TEST(Executive, KeepsPeriodsAndPhasesAcrossSkippedSlots) {
  constexpr Task<Ctx> table[] = {{"slow", &slow, 1, 0, 500}, {"c3", &c3, 3, 1, 10}, {"d10", &d10, 10, 5, 10}};
  VirtualClock clk;
  Ctx ctx;
  ctx.clock = &clk;
  Executive<Ctx, 3> ex(table, clk, clk, ExecConfig{}, {&on_tick_logged, &on_overrun});
  ex.start();
  for (int k = 0; k < 400; ++k) {
    ctx.work_ns = k % 7 == 3 ? 2'500'000u : k % 11 == 5 ? 4'200'000u : 0u;
    ex.run_one(ctx);
  }
  EXPECT_GT(ex.counters().missed_ticks, 100u);
  std::vector<std::string> want;
  for (const std::uint64_t slot : ctx.slots) {
    want.push_back("tick");
    if (slot % 3 == 1) want.push_back("c3");
    if (slot % 10 == 5) want.push_back("d10");
  }
  EXPECT_EQ(ctx.log, want);
  EXPECT_EQ(ctx.slots.size(), 400u);
}

// A table over 32 tasks (the due set then a 64-bit one), none of period 1 but the slow one, with
// periods and phases that share slots and leave some slots without any: on every slot run, with
// and without missed slots before it, exactly the tasks with slot % period == phase run, in table
// order.
std::vector<std::uint64_t> g_ran;  // the index of each task run, in order
template <std::size_t I>
void record(Ctx&) {
  g_ran.push_back(I);
}
template <std::size_t... I>
constexpr std::array<Task<Ctx>, sizeof...(I) + 1> wide_table(std::index_sequence<I...>) {
  return {Task<Ctx>{"slow", &slow, 1, 0, 500},
          Task<Ctx>{"t", &record<I>, static_cast<std::uint16_t>(2 + I % 9), static_cast<std::uint16_t>((I * 5) % (2 + I % 9)), 10}...};
}
constexpr auto kWide = wide_table(std::make_index_sequence<39>{});

TEST(Executive, RunsExactlyTheDueTasksOfAWideTableAcrossSkippedSlots) {
  Task<Ctx> table[kWide.size()];
  for (std::size_t i = 0; i < kWide.size(); ++i) table[i] = kWide[i];
  VirtualClock clk;
  Ctx ctx;
  ctx.clock = &clk;
  Executive<Ctx, kWide.size()> ex(table, clk, clk, ExecConfig{}, {&on_tick, &on_overrun});
  ex.start();
  g_ran.clear();
  std::vector<std::uint64_t> want;
  for (int k = 0; k < 600; ++k) {
    ctx.work_ns = k % 13 == 4 ? 3'300'000u : 0u;
    const std::uint64_t slot = ex.run_one(ctx).slot;
    for (std::size_t i = 1; i < kWide.size(); ++i) {
      if (slot % kWide[i].period_ticks == kWide[i].phase_ticks) want.push_back(i - 1);
    }
  }
  EXPECT_EQ(ex.counters().missed_ticks, 92u);  // two slots after each of the 46 long ticks
  EXPECT_EQ(g_ran, want);
  EXPECT_EQ(ex.task_stats(0).count, 600u);
}

TEST(Executive, ASingleLongTickIsOneOverrunAsLateAsItWas) {
  constexpr Task<Ctx> table[] = {{"slow", &slow, 1, 0, 500}};
  VirtualClock clk;
  Ctx ctx;
  ctx.clock = &clk;
  Executive<Ctx, 1> ex(table, clk, clk, ExecConfig{}, {&on_tick, &on_overrun});
  ex.start();
  ex.run_one(ctx);
  ctx.work_ns = 10'000'000;  // one 10 ms tick (a stall)
  ex.run_one(ctx);           // slot 1: 1 -> 11 ms, due by 2 ms
  ASSERT_EQ(ctx.overruns.size(), 1u);
  EXPECT_EQ(ctx.overruns[0].streak, 1u);
  EXPECT_EQ(ctx.overruns[0].late_ns, 9'000'000u);
  EXPECT_EQ(ctx.overruns[0].missed, 9u);
}

TEST(Executive, CountsTasksOverTheirBudget) {
  constexpr Task<Ctx> table[] = {{"slow", &slow, 1, 0, 100}};
  VirtualClock clk;
  Ctx ctx;
  ctx.clock = &clk;
  Executive<Ctx, 1> ex(table, clk, clk, ExecConfig{});
  ex.start();
  ctx.work_ns = 100'000;  // exactly the budget: not over
  ex.run_one(ctx);
  ctx.work_ns = 100'001;
  ex.run_one(ctx);
  EXPECT_EQ(ex.over_budget(0), 1u);
  EXPECT_EQ(ex.task_stats(0).max_ns, 100'001u);
  EXPECT_EQ(ex.task_stats(0).min_ns, 100'000u);
  EXPECT_EQ(ex.task_stats(0).hist_us[100], 2u);
  EXPECT_EQ(ex.counters().overruns, 0u);
}

TEST(TimingStats, HistogramHasAnOverflowBin) {
  exo::exec::TimingStats s;
  s.add(999'999);    // 999 us bin
  s.add(1'000'000);  // overflow
  s.add(50'000'000);
  EXPECT_EQ(s.hist_us[999], 1u);
  EXPECT_EQ(s.hist_us[exo::exec::kHistBins], 2u);
  EXPECT_EQ(s.quantile_us(0.3), 1000u);
}

}  // namespace
