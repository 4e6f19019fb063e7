// Cost of the executive itself: one tick of a 12-task table of empty tasks on the virtual clock.
#include <benchmark/benchmark.h>

#include "firmware/exec/executive.hpp"
#include "firmware/exec/virtual_clock.hpp"

namespace {
struct Ctx {
  unsigned long n = 0;
};
void work(Ctx& c) { benchmark::DoNotOptimize(++c.n); }
constexpr exo::exec::Task<Ctx> kTable[] = {
    {"t1", &work, 1, 0, 10},  {"t2", &work, 3, 0, 10},   {"t3", &work, 1, 0, 10}, {"t4", &work, 1, 0, 10},
    {"t5", &work, 1, 0, 10},  {"t6", &work, 3, 0, 10},   {"t7", &work, 1, 0, 10}, {"t8", &work, 1, 0, 10},
    {"t9", &work, 3, 0, 10},  {"t10", &work, 1, 0, 10},  {"t11", &work, 10, 5, 10}, {"t12", &work, 100, 7, 10},
};

void BM_ExecutiveTick12Tasks(benchmark::State& st) {
  exo::exec::VirtualClock clk;
  Ctx ctx;
  exo::exec::Executive<Ctx, 12> ex(kTable, clk, clk, exo::exec::ExecConfig{});
  ex.start();
  for (auto _ : st) ex.run_one(ctx);
  st.SetItemsProcessed(static_cast<long>(st.iterations()));
}
BENCHMARK(BM_ExecutiveTick12Tasks);
}  // namespace

BENCHMARK_MAIN();
