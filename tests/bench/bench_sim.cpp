// The sim board's speed: a 10 s scenario with the full plant (finger, coil, exoskeleton, PSDs,
// PUMA 560 with arm power on, F/T) at 10 kHz behind the register-level emulators, driven tick by
// tick through the real drivers, in lockstep. The real-time factor is simulated seconds per wall
// second (the issue asks for >= 50). Recorded in docs/sim.md.
#include <benchmark/benchmark.h>

// The sim board only (another board's build has no plant to measure).
#if __has_include("emu/cards.hpp")
#include <ctime>
#include <memory>

#include "board.hpp"
#include "firmware/app/app.hpp"
#include "firmware/exec/executive.hpp"
#include "firmware/exec/virtual_clock.hpp"
#include "tests/support/sim_standin.hpp"

namespace {

constexpr const char* kScenario = "scenarios/wall_push.toml";
constexpr std::uint64_t kTicks = 10'000;  // 10 s at 1 kHz

std::unique_ptr<exo::board::Platform> open_platform() {
  auto p = std::make_unique<exo::board::Platform>();
  p->set_scenario_path(kScenario);
  if (p->open(stderr) != exo::Status::kOk) return nullptr;
  return p;
}

// Full plant + emulators + the drivers of every card, 10 s per iteration.
void BM_Sim10sScenarioFullPlantLockstep(benchmark::State& st) {
  std::uint64_t steps = 0;
  double cpu_s = 0;
  for (auto _ : st) {
    st.PauseTiming();
    auto plat = open_platform();
    if (!plat) {
      st.SkipWithError("scenario did not open (run from the repository root)");
      return;
    }
    exo::test::SimStandIn fw(plat->io());
    plat->on_tick(0);
    if (!fw.init()) {
      st.SkipWithError("drivers did not initialise");
      return;
    }
    st.ResumeTiming();
    const std::clock_t c0 = std::clock();
    for (std::uint64_t k = 1; k <= kTicks; ++k) {
      fw.tick();
      plat->idle(1'000'000);
      plat->on_tick(k * 1'000'000);
    }
    cpu_s += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    steps += plat->plant_steps();
    benchmark::DoNotOptimize(plat->plant().puma.s.q_rad[1]);
  }
  st.counters["plant_steps_per_iter"] = static_cast<double>(steps) / static_cast<double>(st.iterations());
  // Simulated seconds per wall second: 10 s per iteration.
  st.counters["realtime_factor"] = benchmark::Counter(10.0 * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  // The same per CPU second of this process: what the machine gives when it is not shared.
  st.counters["realtime_factor_cpu"] = cpu_s > 0 ? 10.0 * static_cast<double>(st.iterations()) / cpu_s : 0.0;
}
BENCHMARK(BM_Sim10sScenarioFullPlantLockstep)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

// One plant step with everything moving (PUMA powered), for the cost breakdown.
void BM_SimPlantStep(benchmark::State& st) {
  exo::sim::Plant p;
  p.reset(1);
  p.set_arm_power(true);
  for (auto _ : st) {
    p.step();
    benchmark::DoNotOptimize(p.puma.s.q_rad[0]);
  }
  st.SetItemsProcessed(static_cast<long>(st.iterations()));
}
BENCHMARK(BM_SimPlantStep);

// The composed image (App, the task table, executive, telemetry log off) on the sim board in
// lockstep: what `make run` costs per simulated second with the tasks as they are today.
void BM_Sim10sImageLockstep(benchmark::State& st) {
  for (auto _ : st) {
    st.PauseTiming();
    static exo::app::App* app = nullptr;
    delete app;
    app = new exo::app::App();
    app->platform.set_scenario_path(kScenario);
    if (app->platform.open(stderr) != exo::Status::kOk || !exo::app::init(*app, stderr)) {
      st.SkipWithError("image did not initialise");
      return;
    }
    exo::exec::VirtualClock clk;
    exo::exec::Executive<exo::app::App, exo::app::kTaskCount> ex(exo::app::kTaskTable, clk, clk, exo::exec::ExecConfig{},
                                                                 {&exo::app::on_tick_start, &exo::app::on_overrun,
                                                                  &exo::app::on_idle});
    ex.start();
    st.ResumeTiming();
    ex.run(*app, kTicks);
    benchmark::DoNotOptimize(app->platform.plant_steps());
  }
  st.counters["realtime_factor"] = benchmark::Counter(10.0 * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Sim10sImageLockstep)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

}  // namespace
#endif

BENCHMARK_MAIN();
