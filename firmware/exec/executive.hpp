// The cyclic executive: one thread, one constexpr task table, a fixed base tick.
//
// Each tick: sleep to the absolute deadline, note the wake latency, call the tick-start hook,
// run every due task (slot % period == phase: the tasks of period 1 always, each other task at the
// slot it is next due, kept from its last run; no division per task and tick) in table order (the
// table puts reads first and writes last), and time each task on the meter clock (one reading per
// task: from the previous task's end to its own). Overrun policy: a tick that ends after the next deadline is an
// overrun; the next tick then runs at once, slots whose time has wholly passed are counted as
// missed and skipped (never replayed in a burst). Every overrun is reported to the overrun hook
// (the streak so far, how late the tick ended, the slots skipped); the executive keeps no fault
// state: the supervisor decides what latches (firmware/core/fault.hpp) and forces safe outputs.
// The executive keeps ticking after that so the link can still report.
#pragma once
#include <array>
#include <bit>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <type_traits>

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
  static_assert(N >= 1 && N <= 64, "a task table of 1 to 64 tasks (one bit each in a tick's due set)");
  using Mask = std::conditional_t<(N <= 32), std::uint32_t, std::uint64_t>;

 public:
  using Table = Task<Ctx>[N];

  Executive(const Table& table, Clock& sched, Clock& meter, ExecConfig cfg, Hooks<Ctx> hooks = {})
      : table_(table), sched_(sched), meter_(meter), cfg_(cfg), hooks_(hooks) {
    for (std::size_t i = 0; i < N; ++i) {
      budget_ns_[i] = static_cast<std::uint64_t>(table[i].budget_us) * 1000u;
      if (table[i].period_ticks == 1) {
        every_tick_ |= Mask{1} << i;
      } else {
        periodic_[periodic_count_++] = static_cast<std::uint8_t>(i);
      }
    }
    resync();
  }

  // Sets the time origin: the first tick is due now.
  void start() {
    next_deadline_ = sched_.now_ns();
    slot_ = 0;
    resync();
  }

  // Runs one tick (sleeping until it is due). Returns the tick's information.
  TickInfo run_one(Ctx& ctx) {
    sched_.sleep_until_ns(next_deadline_);
    const std::uint64_t wake = sched_.now_ns();
    const TickInfo info{slot_, next_deadline_, wake};
    wake_latency_.add(wake > next_deadline_ ? wake - next_deadline_ : 0);
    if (hooks_.tick_start) hooks_.tick_start(ctx, info);

    // The due set, one bit per task in table order: the period-1 tasks, and on a slot where some
    // other task is due, those (each then moved on to its next slot).
    Mask due = every_tick_;
    if (slot_ == next_event_) due |= take_periodic_due();
    // One meter reading per task: a task's time runs from the previous due task's end (the
    // executive's few instructions between two tasks counted to the next one).
    std::uint64_t a = meter_.now_ns();
    for (; due != 0; due &= due - 1) {
      const auto i = static_cast<std::size_t>(std::countr_zero(due));
      table_[i].fn(ctx);
      const std::uint64_t end = meter_.now_ns();
      const std::uint64_t dt = end - a;
      a = end;
      task_stats_[i].add(dt);
      if (dt > budget_ns_[i]) ++over_budget_[i];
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
  static constexpr std::uint64_t kNever = UINT64_MAX;

  // The slot moves on by n (1, or more after missed slots). Each task of period > 1 keeps the
  // slot it is next due (never behind the slot: take_periodic_due moves a task on as it comes
  // due), so a step of one needs nothing more; after missed slots every such slot is found again
  // (the divisions only then).
  void advance(std::uint64_t n) {
    slot_ += n;
    if (n != 1) resync();
  }
  // Each task of period > 1: its first slot from slot_ on with slot % period == phase.
  void resync() {
    std::uint64_t next = kNever;
    for (std::size_t k = 0; k < periodic_count_; ++k) {
      const Task<Ctx>& t = table_[periodic_[k]];
      const std::uint64_t mod = slot_ % t.period_ticks;
      const std::uint64_t ahead = t.phase_ticks >= mod ? t.phase_ticks - mod : t.period_ticks + t.phase_ticks - mod;
      next_due_[k] = slot_ + ahead;
      if (next_due_[k] < next) next = next_due_[k];
    }
    next_event_ = next;
  }
  // On a slot where a task of period > 1 is due: those tasks' bits, each moved on by its period.
  Mask take_periodic_due() {
    Mask due = 0;
    std::uint64_t next = kNever;
    for (std::size_t k = 0; k < periodic_count_; ++k) {
      if (next_due_[k] == slot_) {
        due |= Mask{1} << periodic_[k];
        next_due_[k] += table_[periodic_[k]].period_ticks;
      }
      if (next_due_[k] < next) next = next_due_[k];
    }
    next_event_ = next;
    return due;
  }
  const Table& table_;
  Clock& sched_;
  Clock& meter_;
  ExecConfig cfg_;
  Hooks<Ctx> hooks_;
  std::uint64_t next_deadline_ = 0;
  std::uint64_t slot_ = 0;
  Mask every_tick_ = 0;                        // the tasks of period 1
  std::array<std::uint8_t, N> periodic_{};      // the others' indices, in table order
  std::size_t periodic_count_ = 0;
  std::array<std::uint64_t, N> next_due_{};     // periodic_[k]'s next slot (>= slot_)
  std::uint64_t next_event_ = kNever;           // the least of next_due_
  std::array<std::uint64_t, N> budget_ns_{};    // each task's budget_us in ns
  ExecCounters counters_{};
  std::array<TimingStats, N> task_stats_{};
  std::array<std::uint64_t, N> over_budget_{};
  TimingStats wake_latency_{};
};

}  // namespace exo::exec
