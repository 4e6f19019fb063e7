// Clay (host_tools/clay) costs: NURBS evaluation and contact search in points per second, direct
// FFD solves per second, and the stream step (one model update) in steps per second, elastic and
// plastic. The default block: degrees (3, 2, 3), 11 x 4 x 11 control points, 17 x 17 nodes.
#include <benchmark/benchmark.h>

#include <memory>
#include <random>

#include "host_tools/clay/clay_source.hpp"
#include "host_tools/clay/contact.hpp"
#include "host_tools/clay/direct_ffd.hpp"

namespace {

clay::NurbsVolume default_block() {
  const clay::ClayParams p;
  return clay::make_box_volume(p.degree, p.n_ctrl, p.origin_m, p.size_m);
}

void BM_ClayNurbsEvaluate(benchmark::State& st) {
  const clay::NurbsVolume v = default_block();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> d(0.0, 1.0);
  std::vector<Eigen::Vector3d> uvw(1024);
  for (auto& u : uvw) u = {d(rng), d(rng), d(rng)};
  size_t i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(v.evaluate(uvw[i++ & 1023]));
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_ClayNurbsEvaluate);

void BM_ClayNurbsFirstDerivatives(benchmark::State& st) {
  const clay::NurbsVolume v = default_block();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> d(0.0, 1.0);
  std::vector<Eigen::Vector3d> uvw(1024);
  for (auto& u : uvw) u = {d(rng), d(rng), d(rng)};
  size_t i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(v.jet(uvw[i++ & 1023]));
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_ClayNurbsFirstDerivatives);

// Nodal mapping + Newton on a dented block (so Newton has work to do).
void BM_ClayContactSearch(benchmark::State& st) {
  clay::NurbsVolume v = default_block();
  clay::SurfaceContact c(v, {}, static_cast<int>(st.range(0)));
  const clay::ContactResult r = c.find(v, 0.0, 0.0);
  const clay::PointConstraint pc{r.uvw, r.point + Eigen::Vector3d(0.002, -0.006, 0.001)};
  clay::DirectFfd ffd;
  ffd.deform(v, std::span<const clay::PointConstraint>(&pc, 1));
  c.refresh(v);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-0.03, 0.03);
  std::vector<Eigen::Vector2d> xz(1024);
  for (auto& p : xz) p = {d(rng), d(rng)};
  size_t i = 0;
  for (auto _ : st) {
    const auto& p = xz[i++ & 1023];
    benchmark::DoNotOptimize(c.find(v, p[0], p[1]));
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_ClayContactSearch)->Arg(17)->Arg(33);

// Direct FFD: solve for N simultaneous point constraints on the top face.
void BM_ClayDirectFfdSolve(benchmark::State& st) {
  const clay::NurbsVolume v = default_block();
  std::vector<clay::PointConstraint> cs;
  for (int k = 0; k < st.range(0); ++k) {
    const Eigen::Vector3d uvw(0.3 + 0.1 * k, 1.0, 0.5 - 0.05 * k);
    cs.push_back({uvw, v.evaluate(uvw) + Eigen::Vector3d(0, -0.002, 0)});
  }
  clay::DirectFfd ffd;
  for (auto _ : st) benchmark::DoNotOptimize(ffd.solve(v, cs).rank);
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_ClayDirectFfdSolve)->Arg(1)->Arg(4);

// One model update as the streamer triggers it: elastic (contact search only) and plastic
// (contact, direct FFD, node refresh, contact again). The finger sinks 10 um per step.
void stream_step(benchmark::State& st, bool plastic) {
  clay::ClayParams p;
  p.rate_hz = 100.0;
  auto src = std::make_unique<clay::ClaySource>(p);
  hapticctl::FingerFeedback fb;
  fb.valid = true;
  double t = 0.0, pos = 0.0, vel = 0.0;
  for (auto _ : st) {
    t += 0.01;
    const double surface = src->model().surface_m();
    if (plastic && surface < -0.12) {  // 2 cm dented: start on a fresh block
      st.PauseTiming();
      src = std::make_unique<clay::ClaySource>(p);
      st.ResumeTiming();
    }
    // Plastic: 10 um beyond the yield depth; elastic: half of it.
    fb.finger_pos_m = plastic ? src->model().surface_m() - 0.0015 - 1e-5 : -0.10075;
    fb.force_n = plastic ? 3.0 : 1.5;
    src->next(t, fb, pos, vel);
    benchmark::DoNotOptimize(pos);
  }
  if (plastic && src->model().n_plastic() == 0) st.SkipWithError("no plastic update happened");
  st.SetItemsProcessed(st.iterations());
}
void BM_ClayStreamStepElastic(benchmark::State& st) { stream_step(st, false); }
void BM_ClayStreamStepPlastic(benchmark::State& st) { stream_step(st, true); }
BENCHMARK(BM_ClayStreamStepElastic);
BENCHMARK(BM_ClayStreamStepPlastic);

}  // namespace

BENCHMARK_MAIN();
