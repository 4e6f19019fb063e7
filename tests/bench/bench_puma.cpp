// PUMA 560 model costs on the same 64 states (q within limits, |qd| <= 3 rad/s, |qdd| <= 10
// rad/s^2): the abbreviated closed form in double and in q16_16 (sin/cos included), the full
// RNE, KDL's ChainIdSolver_RNE; and one whole control step (admittance + IK + computed torque).
#include <benchmark/benchmark.h>

#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <random>
#include <vector>

#include "firmware/control/puma_control.hpp"
#include "firmware/control/puma_loop.hpp"
#include "firmware/control/puma_rne.hpp"
#include "tests/support/puma_kdl_chain.hpp"

namespace puma = exo::control::puma;

namespace {

struct State {
  puma::Vec6 q, qd, qdd;
};

const std::vector<State>& states() {
  static const std::vector<State> s = [] {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<State> v(64);
    for (State& st : v) {
      for (int i = 0; i < 6; ++i) {
        st.q[i] = puma::kJointMax_rad[static_cast<unsigned>(i)] * u(rng);
        st.qd[i] = 3.0 * u(rng);
        st.qdd[i] = 10.0 * u(rng);
      }
    }
    return v;
  }();
  return s;
}

void BM_PumaAbbrevTorqueDouble(benchmark::State& bs) {
  std::size_t k = 0;
  for (auto _ : bs) {
    const State& s = states()[k++ & 63];
    benchmark::DoNotOptimize(puma::abbrev_torque(s.q, s.qd, s.qdd));
  }
}
BENCHMARK(BM_PumaAbbrevTorqueDouble);

void BM_PumaAbbrevTorqueQ16(benchmark::State& bs) {
  std::size_t k = 0;
  for (auto _ : bs) {
    const State& s = states()[k++ & 63];
    benchmark::DoNotOptimize(puma::abbrev_torque_q16(s.q, s.qd, s.qdd));
  }
}
BENCHMARK(BM_PumaAbbrevTorqueQ16);

void BM_PumaRneFull(benchmark::State& bs) {
  std::size_t k = 0;
  for (auto _ : bs) {
    const State& s = states()[k++ & 63];
    benchmark::DoNotOptimize(puma::rne(s.q, s.qd, s.qdd));
  }
}
BENCHMARK(BM_PumaRneFull);

void BM_PumaKdlRne(benchmark::State& bs) {
  const KDL::Chain chain = exo::test::make_puma_kdl_chain();
  KDL::ChainIdSolver_RNE solver(chain, KDL::Vector(0, 0, -puma::kGravity_mps2));
  KDL::JntArray q(6), qd(6), qdd(6), tau(6);
  KDL::Wrenches fext(chain.getNrOfSegments(), KDL::Wrench::Zero());
  std::size_t k = 0;
  for (auto _ : bs) {
    const State& s = states()[k++ & 63];
    for (int i = 0; i < 6; ++i) {
      q(i) = s.q[i];
      qd(i) = s.qd[i];
      qdd(i) = s.qdd[i];
    }
    benchmark::DoNotOptimize(solver.CartToJnt(q, qd, qdd, fext, tau));
    benchmark::DoNotOptimize(tau.data.data());
  }
}
BENCHMARK(BM_PumaKdlRne);

void BM_PumaMassMatrixFull(benchmark::State& bs) {
  std::size_t k = 0;
  for (auto _ : bs) benchmark::DoNotOptimize(puma::mass_matrix(states()[k++ & 63].q));
}
BENCHMARK(BM_PumaMassMatrixFull);

void BM_PumaLoopAdmittanceStep(benchmark::State& bs) {
  puma::PumaLoop loop;
  puma::Vec6 q;
  q << 0.0, -0.35, 0.5, 0.0, 0.75, 0.0;
  const std::array<double, 6> ft0{}, ft{0.0, 5.0, 3.0, 0.0, 0.0, 0.0};
  loop.engage(q, ft0);
  for (auto _ : bs) benchmark::DoNotOptimize(loop.step(q, ft, true, 3e-3).tau_nm);
}
BENCHMARK(BM_PumaLoopAdmittanceStep);

}  // namespace

BENCHMARK_MAIN();
