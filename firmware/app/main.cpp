// exohaptics image entry point: parse, bring the board up, make the process real-time, run the
// executive, leave the outputs safe, report.
#include <csignal>
#include <cstdio>
#include <cstring>

#include "firmware/app/app.hpp"
#include "firmware/app/app_counters.hpp"
#include "firmware/app/cli.hpp"
#include "firmware/app/stats_report.hpp"
#include "firmware/core/alloc_guard.hpp"
#include "firmware/exec/rt_clock.hpp"
#include "firmware/exec/rt_setup.hpp"
#include "firmware/exec/virtual_clock.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// --lockstep-host: the virtual clock does not start the next tick until the host has
// acknowledged the telemetry of the last (LinkTask::await_host_sync), so the graphics host's
// surface updates land at the tick they were computed for and a run repeats exactly. The wait
// is the clock's, between ticks: no task blocks. A host that stays silent ends the run (exit 7).
class HostSyncClock final : public exo::Clock {
 public:
  static constexpr std::uint64_t kTimeoutNs = 10'000'000'000ull;  // wall time, generous for a loaded machine
  HostSyncClock(exo::exec::VirtualClock& v, exo::app::LinkTask& link) : v_(v), link_(link) {}
  std::uint64_t now_ns() override { return v_.now_ns(); }
  void sleep_until_ns(std::uint64_t t_ns) override {
    if (!failed_ && !link_.await_host_sync(kTimeoutNs, stderr)) {
      failed_ = true;
      g_stop = 1;
    }
    v_.sleep_until_ns(t_ns);
  }
  bool failed() const { return failed_; }

 private:
  exo::exec::VirtualClock& v_;
  exo::app::LinkTask& link_;
  bool failed_ = false;
};

int board_option(void* ctx, int argc, char** argv, int i, std::FILE* err) {
  return static_cast<exo::board::Platform*>(ctx)->parse_option(argc, argv, i, err);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace exo;
  // All static control state lives in .exo_state (linker/exohaptics.ld).
  [[gnu::section(".exo_state")]] static app::App g_app;
  app::App& a = g_app;

  app::Options opt;
  switch (app::parse_args(argc, argv, opt, &board_option, &a.platform, stderr)) {
    case app::ParseResult::kHelp: return 0;
    case app::ParseResult::kError: return 2;
    case app::ParseResult::kOk: break;
  }
  if (!a.link.configure(opt.link, stderr)) return 2;
  if (opt.lockstep_host && std::strcmp(board::kName, "sim") != 0) {
    std::fprintf(stderr, "exohaptics: --lockstep-host is for the sim board (a rig's clock does not wait)\n");
    return 2;
  }
  if (opt.lockstep_host) a.link.enable_host_sync();

  if (a.platform.open(stderr) != Status::kOk) {
    std::fprintf(stderr, "exohaptics: board %s could not be opened; outputs untouched\n", board::kName);
    return 3;
  }
  if (!opt.duration_given && a.platform.default_duration_s() > 0) opt.duration_s = a.platform.default_duration_s();
  if (opt.log && !a.log.open(opt.log, stderr)) {
    a.platform.close();
    return 6;
  }

  if (!opt.lockstep) {
    const int failed = exec::rt_setup(opt.rt, stderr);
    if (failed > 0) {
      if (!opt.allow_non_rt) {
        std::fprintf(stderr, "exohaptics: %d real-time setup step(s) failed; refusing to run (use --allow-non-rt to run anyway)\n",
                     failed);
        a.platform.close();
        return 4;
      }
      std::fprintf(stderr, "exohaptics: running without full real-time guarantees (--allow-non-rt)\n");
    }
  }

  a.overrun_streak_limit = opt.overrun_streak;
  a.stall_ns = static_cast<std::uint64_t>(opt.stall_ms) * 1'000'000u;
  a.gains = opt.gains;
  if (!app::init(a, stderr)) {
    std::fprintf(stderr, "exohaptics: board %s: initialisation failed (see above); outputs left safe, exit code 5\n", board::kName);
    app::force_safe_outputs(a);
    a.platform.close();
    return 5;
  }

  // cli.cpp names the modes in CtMode order: ct, ct-full, pd, pd-gravity.
  static_assert(static_cast<int>(control::puma::CtMode::kJointPd) == 2 &&
                static_cast<int>(control::puma::CtMode::kJointPdGravity) == 3);
  if (opt.puma_circle_mode >= 0 || opt.puma_sine_axis >= 0) {
    a.puma.circle_mode = true;
    a.puma.loop.controller().set_mode(static_cast<control::puma::CtMode>(opt.puma_circle_mode >= 0 ? opt.puma_circle_mode : 0));
  }
  if (opt.puma_sine_axis >= 0) {
    control::puma::CircleConfig c{};
    c.shape = control::puma::CircleConfig::Shape::kLineSine;
    c.axis = opt.puma_sine_axis;
    c.radius_m = opt.puma_sine_amp_m;
    c.rate_radps = 2.0 * control::puma::kPi * opt.puma_sine_hz;
    a.puma.circle = control::puma::CircleTrajectory(c);
  }

  if (opt.coil_test.on()) a.haptics.set_force_test(opt.coil_test);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  static exec::RtClock rt_clock;
  static exec::VirtualClock virtual_clock;
  static HostSyncClock host_sync_clock(virtual_clock, a.link);
  Clock& sched = opt.lockstep_host ? static_cast<Clock&>(host_sync_clock)
                 : opt.lockstep    ? static_cast<Clock&>(virtual_clock)
                                   : static_cast<Clock&>(rt_clock);
  a.clock = &sched;
  exec::ExecConfig cfg;
  static exec::Executive<app::App, app::kTaskCount> ex(app::kTaskTable, sched, rt_clock, cfg,
                                                        {&app::on_tick_start, &app::on_overrun, &app::on_idle});

  const std::uint64_t ticks = opt.duration_s > 0
                                  ? static_cast<std::uint64_t>(opt.duration_s * 1e9 / static_cast<double>(cfg.period_ns) + 0.5)
                                  : UINT64_MAX;
  const std::uint64_t wall0 = rt_clock.now_ns();
  alloc_guard::arm();
  ex.start();
  ex.run(a, ticks, &g_stop);
  alloc_guard::disarm();
  const double wall_s = static_cast<double>(rt_clock.now_ns() - wall0) * 1e-9;

  app::force_safe_outputs(a);
  a.link.close();
  a.log.close();
  a.platform.close();

  std::printf("exohaptics: board %s, %s clock, state %s, faults 0x%08x, allocations after start %llu\n", board::kName,
              opt.lockstep ? "virtual (lockstep)" : "real-time", app::to_string(a.supervisor.state()),
              a.supervisor.faults().bits, static_cast<unsigned long long>(alloc_guard::after_arm_count()));
  // The latched faults by name (firmware/core/fault.hpp), one line, for the reader and for the
  // scenarios' [expect] runner.
  if (a.supervisor.faults().any()) {
    std::fputs("exohaptics: latched:", stdout);
    const char* sep = " ";
    for (unsigned i = 0; i < static_cast<unsigned>(Fault::kCount); ++i)
      if (a.supervisor.faults().has(static_cast<Fault>(i))) {
        std::printf("%s%s", sep, to_string(static_cast<Fault>(i)));
        sep = "; ";
      }
    std::fputs("\n", stdout);
  }
  app::print_app_counters(a, stdout);
  {
    const auto& pk = a.puma.residual.peak_nm;
    std::printf("puma torque residual: peak |r| %.2f %.2f %.2f %.2f %.2f %.2f N m (thresholds %.1f %.1f %.1f %.1f %.1f %.1f); "
                "puma response: peak velocity change %.2f of its bound\n",
                pk[0], pk[1], pk[2], pk[3], pk[4], pk[5], app::kPumaResidualNm[0], app::kPumaResidualNm[1],
                app::kPumaResidualNm[2], app::kPumaResidualNm[3], app::kPumaResidualNm[4], app::kPumaResidualNm[5],
                a.puma.response.max_ratio);
    const auto& pv = a.puma.pot.peak_v;
    std::printf("puma pots: peak |pot - encoder| %.1f %.1f %.1f %.1f %.1f %.1f mV (tolerance %.0f), %u readings over it\n",
                1e3 * pv[0], 1e3 * pv[1], 1e3 * pv[2], 1e3 * pv[3], 1e3 * pv[4], 1e3 * pv[5], 1e3 * app::kPumaPotToleranceV,
                a.puma.pot.mismatches.n);
  }
  if (opt.puma_circle_mode >= 0 || opt.puma_sine_axis >= 0) {
    // When the trajectory started, on the run's clock (the reference is a function of the time
    // since then: the experiments draw it beside the measured path).
    const double start_s = static_cast<double>(ex.counters().ticks_run) * 1e-9 * static_cast<double>(cfg.period_ns) - a.puma.circle.time_s();
    std::printf("puma %s: RMS tracking error %.3f mm, max %.3f mm over %llu control periods from %.1f s into the "
                "trajectory (started at %.3f s); torque saturations %llu, kinematic faults %llu\n",
                opt.puma_sine_axis >= 0 ? "sine" : "circle", 1e3 * a.puma.circle_rms_m(), 1e3 * a.puma.circle_max_m,
                static_cast<unsigned long long>(a.puma.circle_samples), app::PumaApp::kCircleSettleS, start_s,
                static_cast<unsigned long long>(a.puma.saturations.n),
                static_cast<unsigned long long>(a.puma.kin_faults.n));
  }
  if (opt.stats) app::print_stats(ex, wall_s, stdout);
  if (opt.stats_json) {
    std::FILE* f = std::fopen(opt.stats_json, "w");
    if (!f) {
      std::fprintf(stderr, "exohaptics: cannot write %s\n", opt.stats_json);
      return 6;
    }
    app::write_stats_json(ex, wall_s, board::kName, opt.lockstep, f);
    std::fclose(f);
  }
  return host_sync_clock.failed() ? 7 : 0;
}
