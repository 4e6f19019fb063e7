// The cyclic executive: one thread, one constexpr task table, a fixed base tick.
//
// Each tick: sleep to the absolute deadline, note the wake latency, call the tick-start hook,
// run every due task (slot % period == phase: each task's remainder follows the slot, no division
// per task and tick) in table order (the table puts reads first and writes last), and time each
// task on the meter clock (one reading per task: from the previous task's end to its own). Overrun policy: a tick that ends after the next deadline is an
// overrun; the next tick then runs at once, slots whose time has wholly passed are counted as
// missed and skipped (never replayed in a burst). Every overrun is reported to the overrun hook
// (the streak so far, how late the tick ended, the slots skipped); the executive keeps no fault
// state: the supervisor decides what latches (firmware/core/fault.hpp) and forces safe outputs.
// The executive keeps ticking after that so the link can still report.
#pragma once
#include <array>
#include <csignal>
#include <cstddef>
#include <cstdint>

#include "firmware/core/clock.hpp"
#include "firmware/exec/task.hpp"
#include "firmware/exec/timing_stats.hpp"

namespace exo::exec {

struct ExecConfig {
  std::uint64_t period_ns = 1'000'000;  // 1 kHz base tick
};

// One overrun, as reported to the hook.
struct OverrunReport {
  std::uint32_t streak;   // overruns in a row, this one included
  std::uint64_t late_ns;  // how long after its slot's end the tick ended
  std::uint64_t missed;   // whole slots skipped because of it
};

struct TickInfo {
  std::uint64_t slot;         // logical tick index since start (skipped slots included)
  std::uint64_t deadline_ns;  // when this tick was due on the scheduling clock
  std::uint64_t wake_ns;      // when it actually started
};

template <class Ctx>
struct Hooks {
  void (*tick_start)(Ctx&, const TickInfo&) = nullptr;
  void (*overrun)(Ctx&, const OverrunReport&) = nullptr;
  // After the tick's tasks, with the time left before the next deadline (0 if late): for
  // bounded background work such as draining the telemetry log ring. Not timed as a task.
  void (*idle)(Ctx&, std::uint64_t ns_left) = nullptr;
};

struct ExecCounters {
  std::uint64_t ticks_run = 0;
  std::uint64_t missed_ticks = 0;
  std::uint64_t overruns = 0;
  std::uint32_t overrun_streak = 0;
  std::uint32_t max_overrun_streak = 0;
  std::uint64_t max_late_ns = 0;  // the latest any tick ended after its slot
};

template <class Ctx, std::size_t N>
class Executive {
 public:
  using Table = Task<Ctx>[N];

  Executive(const Table& table, Clock& sched, Clock& meter, ExecConfig cfg, Hooks<Ctx> hooks = {})
      : table_(table), sched_(sched), meter_(meter), cfg_(cfg), hooks_(hooks) {}

  // Sets the time origin: the first tick is due now.
  void start() {
    next_deadline_ = sched_.now_ns();
    slot_ = 0;
    slot_mod_.fill(0);
  }

  // Runs one tick (sleeping until it is due). Returns the tick's information.
  TickInfo run_one(Ctx& ctx) {
    sched_.sleep_until_ns(next_deadline_);
    const std::uint64_t wake = sched_.now_ns();
    const TickInfo info{slot_, next_deadline_, wake};
    wake_latency_.add(wake > next_deadline_ ? wake - next_deadline_ : 0);
    if (hooks_.tick_start) hooks_.tick_start(ctx, info);

    // One meter reading per task: a task's time runs from the previous due task's end (the
    // executive's few instructions between two tasks counted to the next one).
    std::uint64_t a = meter_.now_ns();
    for (std::size_t i = 0; i < N; ++i) {
      const Task<Ctx>& t = table_[i];
      const unsigned mod = slot_mod_[i];
      const unsigned next = mod + 1u;
      slot_mod_[i] = static_cast<std::uint16_t>(next == t.period_ticks ? 0u : next);  // the next slot's (advance)
      if (mod != t.phase_ticks) continue;  // t.due(slot_), without a division
      t.fn(ctx);
      const std::uint64_t end = meter_.now_ns();
      const std::uint64_t dt = end - a;
      a = end;
      task_stats_[i].add(dt);
      if (dt > static_cast<std::uint64_t>(t.budget_us) * 1000u) ++over_budget_[i];
    }
    ++counters_.ticks_run;

    const std::uint64_t following = next_deadline_ + cfg_.period_ns;
    if (hooks_.idle) {
      const std::uint64_t now = sched_.now_ns();
      hooks_.idle(ctx, now < following ? following - now : 0);
    }
    const std::uint64_t end = sched_.now_ns();
    if (end > following) {
      ++counters_.overruns;
      ++counters_.overrun_streak;
      if (counters_.overrun_streak > counters_.max_overrun_streak) counters_.max_overrun_streak = counters_.overrun_streak;
      const std::uint64_t missed = (end - following) / cfg_.period_ns;
      counters_.missed_ticks += missed;
      advance(1 + missed);
      next_deadline_ = following + missed * cfg_.period_ns;  // already past: runs at once
      if (end - following > counters_.max_late_ns) counters_.max_late_ns = end - following;
      if (hooks_.overrun) hooks_.overrun(ctx, OverrunReport{counters_.overrun_streak, end - following, missed});
    } else {
      counters_.overrun_streak = 0;
      advance(1);
      next_deadline_ = following;
    }
    return info;
  }

  // Runs until max_ticks ticks have run or *stop becomes non-zero.
  void run(Ctx& ctx, std::uint64_t max_ticks, const volatile std::sig_atomic_t* stop = nullptr) {
    while (counters_.ticks_run < max_ticks && !(stop && *stop)) run_one(ctx);
  }

  const ExecCounters& counters() const { return counters_; }
  const TimingStats& task_stats(std::size_t i) const { return task_stats_[i]; }
  std::uint64_t over_budget(std::size_t i) const { return over_budget_[i]; }
  const TimingStats& wake_latency() const { return wake_latency_; }
  const Task<Ctx>& task(std::size_t i) const { return table_[i]; }
  static constexpr std::size_t size() { return N; }
  const ExecConfig& config() const { return cfg_; }

 private:
  // The slot moves on by n (1, or more after missed slots); each task's slot_ % period follows
  // it: on the common step run_one's task loop has moved it on by one already (a compare per
  // task), the divisions only after missed slots.
  void advance(std::uint64_t n) {
    slot_ += n;
    if (n == 1) return;
    for (std::size_t i = 0; i < N; ++i) slot_mod_[i] = static_cast<std::uint16_t>(slot_ % table_[i].period_ticks);
  }
  const Table& table_;
  Clock& sched_;
  Clock& meter_;
  ExecConfig cfg_;
  Hooks<Ctx> hooks_;
  std::uint64_t next_deadline_ = 0;
  std::uint64_t slot_ = 0;
  std::array<std::uint16_t, N> slot_mod_{};  // slot_ % each task's period
  ExecCounters counters_{};
  std::array<TimingStats, N> task_stats_{};
  std::array<std::uint64_t, N> over_budget_{};
  TimingStats wake_latency_{};
};

}  // namespace exo::exec
