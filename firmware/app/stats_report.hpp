// The timing table printed at exit (--stats) and its JSON form (--stats-json FILE).
// Runs outside the tick loop.
#pragma once
#include <cstdio>

#include "firmware/exec/executive.hpp"

namespace exo::app {

template <class Exec>
void print_stats(const Exec& ex, double wall_s, std::FILE* out) {
  const auto& c = ex.counters();
  std::fprintf(out, "timing: %llu ticks run, %llu missed, %llu overruns (max streak %u, latest %.3f ms late), %.3f s wall\n",
               static_cast<unsigned long long>(c.ticks_run), static_cast<unsigned long long>(c.missed_ticks),
               static_cast<unsigned long long>(c.overruns), c.max_overrun_streak,
               static_cast<double>(c.max_late_ns) * 1e-6, wall_s);
  std::fprintf(out, "%-16s %6s %5s %9s %9s %9s %9s %8s %7s\n", "task", "period", "phase", "runs", "min_us",
               "mean_us", "max_us", "budget", "over");
  for (std::size_t i = 0; i < Exec::size(); ++i) {
    const auto& t = ex.task(i);
    const auto& s = ex.task_stats(i);
    std::fprintf(out, "%-16s %6u %5u %9llu %9.2f %9.2f %9.2f %8u %7llu\n", t.name, t.period_ticks, t.phase_ticks,
                 static_cast<unsigned long long>(s.count), static_cast<double>(s.min_or_zero()) * 1e-3,
                 s.mean_ns() * 1e-3, static_cast<double>(s.max_ns) * 1e-3, t.budget_us,
                 static_cast<unsigned long long>(ex.over_budget(i)));
  }
  const auto& w = ex.wake_latency();
  std::fprintf(out, "%-16s %6s %5s %9llu %9.2f %9.2f %9.2f   p99 < %u us\n", "wake_latency", "", "",
               static_cast<unsigned long long>(w.count), static_cast<double>(w.min_or_zero()) * 1e-3,
               w.mean_ns() * 1e-3, static_cast<double>(w.max_ns) * 1e-3, w.quantile_us(0.99));
}

template <class Exec>
void write_stats_json(const Exec& ex, double wall_s, const char* board, bool lockstep, std::FILE* out) {
  const auto& c = ex.counters();
  std::fprintf(out,
               "{\n  \"board\": \"%s\",\n  \"clock\": \"%s\",\n  \"period_ns\": %llu,\n  \"wall_s\": %.6f,\n"
               "  \"ticks_run\": %llu,\n  \"missed_ticks\": %llu,\n  \"overruns\": %llu,\n"
               "  \"max_overrun_streak\": %u,\n  \"max_late_us\": %.3f,\n  \"tasks\": [\n",
               board, lockstep ? "virtual" : "realtime", static_cast<unsigned long long>(ex.config().period_ns), wall_s,
               static_cast<unsigned long long>(c.ticks_run), static_cast<unsigned long long>(c.missed_ticks),
               static_cast<unsigned long long>(c.overruns), c.max_overrun_streak, static_cast<double>(c.max_late_ns) * 1e-3);
  auto stats = [&](const exec::TimingStats& s) {
    std::fprintf(out, "\"count\": %llu, \"min_us\": %.3f, \"mean_us\": %.3f, \"max_us\": %.3f, \"p99_us\": %u",
                 static_cast<unsigned long long>(s.count), static_cast<double>(s.min_or_zero()) * 1e-3,
                 s.mean_ns() * 1e-3, static_cast<double>(s.max_ns) * 1e-3, s.quantile_us(0.99));
    // The 1 us histogram, sparse: {"bin_us": count}; bin "overflow" holds >= kHistBins us.
    std::fprintf(out, ", \"hist_us\": {");
    bool first = true;
    for (std::uint32_t b = 0; b <= exec::kHistBins; ++b) {
      if (!s.hist_us[b]) continue;
      if (b == exec::kHistBins) std::fprintf(out, "%s\"overflow\": %u", first ? "" : ", ", s.hist_us[b]);
      else std::fprintf(out, "%s\"%u\": %u", first ? "" : ", ", b, s.hist_us[b]);
      first = false;
    }
    std::fprintf(out, "}");
  };
  for (std::size_t i = 0; i < Exec::size(); ++i) {
    const auto& t = ex.task(i);
    std::fprintf(out, "    {\"name\": \"%s\", \"period_ticks\": %u, \"phase_ticks\": %u, \"budget_us\": %u, \"over_budget\": %llu, ",
                 t.name, t.period_ticks, t.phase_ticks, t.budget_us, static_cast<unsigned long long>(ex.over_budget(i)));
    stats(ex.task_stats(i));
    std::fprintf(out, "}%s\n", i + 1 < Exec::size() ? "," : "");
  }
  std::fprintf(out, "  ],\n  \"wake_latency\": {");
  stats(ex.wake_latency());
  std::fprintf(out, "}\n}\n");
}

}  // namespace exo::app
