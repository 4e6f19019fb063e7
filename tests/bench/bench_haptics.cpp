// Haptics timing: one tick of the glue (estimate, render, control) per environment, the
// firmware's admission (table lookup) against the exact bisection, and the table's build.
#include <benchmark/benchmark.h>

#include "firmware/app/haptics.hpp"
#include "firmware/control/admission.hpp"
#include "firmware/control/stability.hpp"
#include "firmware/rig/exo_geometry.hpp"

using namespace exo;
using namespace exo::app;

namespace {

control::Scene one(control::PrimitiveKind k) {
  control::Scene s;
  control::set_name(s.name, "b");
  s.count = 1;
  control::set_name(s.prims[0].name, "p");
  s.prims[0].kind = k;
  s.prims[0].wall = control::WallParams{0.0, control::Side::kAbove, 2000.0, 1.0};
  s.prims[0].clay = control::ClayParams{0.0, control::Side::kAbove, 2000.0, 1.0, 3.0, 0.05, 0.2};
  s.prims[0].button.side = control::Side::kAbove;
  return s;
}

void BM_HapticsTick(benchmark::State& st) {
  static Haptics h;
  h.init(HapticsConfig{});
  (void)h.offer(one(static_cast<control::PrimitiveKind>(st.range(0))));
  h.tick_boundary();
  SensorFrame s;
  s.exo_theta_rad = {1.0471975511965976, 0.0};
  ActuatorFrame a;
  double x = 0;
  for (auto _ : st) {
    x = x > 0.004 ? -0.001 : x + 1e-5;
    s.psd_err_m[0] = x;
    h.estimate(s, nullptr, control::ExoModel<double>::cos_sin(s.exo_theta_rad[0]));
    h.render(true);
    h.control(s, a, true, true, control::exo_gravity(rig::kExoGeometry, s.exo_theta_rad[0], s.exo_theta_rad[1]));
    benchmark::DoNotOptimize(a.coil_current_a);
  }
}
BENCHMARK(BM_HapticsTick)->DenseRange(0, 4)->ArgName("kind");

void BM_AdmitTable(benchmark::State& st) {
  static control::AdmissionTable t;
  if (!t.built()) t.build(control::AdmissionConfig{});
  const control::Scene s = one(control::PrimitiveKind::kWall);
  for (auto _ : st) benchmark::DoNotOptimize(control::admit(s, t).status);
}
BENCHMARK(BM_AdmitTable);

void BM_StabilityLimitsExact(benchmark::State& st) {
  for (auto _ : st)
    benchmark::DoNotOptimize(control::stability_limits(control::kWorstUser, control::kLoopAsImplemented, 2.0).k_max_npm);
}
BENCHMARK(BM_StabilityLimitsExact)->Unit(benchmark::kMillisecond);

void BM_AdmissionTableBuild(benchmark::State& st) {
  control::AdmissionTable t;
  for (auto _ : st) {
    t.build(control::AdmissionConfig{});
    benchmark::DoNotOptimize(t.k_max(1.0));
  }
}
BENCHMARK(BM_AdmissionTableBuild)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
