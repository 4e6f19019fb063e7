#include "firmware/app/app_counters.hpp"

#include "firmware/app/app.hpp"

namespace exo::app {

void collect_app_counters(const App& app, AppCounterValues& out) {
  using C = link::AppCounter;
  const auto set = [&out](C c, std::uint32_t v) { out[static_cast<unsigned>(c)] = v; };
  const drivers::DriverCounters* cards[] = {&app.rig.mio.counters(), &app.rig.ao.counters(), &app.rig.enc.counters(),
                                            &app.rig.trc.counters(), &app.rig.ft.counters()};
  std::uint32_t t = 0, o = 0, r = 0, nr = 0, ba = 0, vf = 0;
  for (const auto* c : cards) {
    t += c->timeouts;
    o += c->overflows;
    r += c->out_of_range;
    nr += c->not_ready;
    ba += c->bad_argument;
    vf += c->verify_failed;
  }
  set(C::kDriverTimeouts, t);
  set(C::kDriverOverflows, o);
  set(C::kDriverOutOfRange, r);
  set(C::kDriverNotReady, nr);
  set(C::kDriverBadArgument, ba);
  set(C::kDriverVerifyFailed, vf);
  const RigIoCounters& io = app.rig.counters();
  set(C::kReadErrors, io.read_errors);
  set(C::kWriteErrors, io.write_errors);
  set(C::kPsdSaturated, io.psd_saturated);
  set(C::kFtInvalid, io.ft_invalid);
  set(C::kLimitClamps, io.limit_clamps);
  set(C::kBadCommands, io.bad_commands);
  const HapticsCounters& h = app.haptics.counters();
  set(C::kCoilForceClamped, h.force_clamped);
  set(C::kCoilOutOfFieldTicks, h.out_of_field_ticks);
  set(C::kPassivityActiveTicks, h.passivity_active_ticks);
  set(C::kScenesInstalled, h.scenes_installed);
  set(C::kScenesRefused, h.scenes_refused);
  set(C::kSurfaceUpdates, h.surface_updates);
  set(C::kSurfaceStale, h.surface_stale);
  set(C::kPumaKinFaults, app.puma.kin_faults);
  set(C::kPumaFtFaults, app.puma.ft_faults);
  set(C::kPumaOverspeed, app.puma.overspeed_faults);
  set(C::kPumaLimitFaults, app.puma.limit_faults);
  set(C::kPumaSaturations, app.puma.saturations);
  set(C::kPumaPowerOffReads, app.puma.power_off_reads);
  set(C::kPumaPotMismatches, app.puma.pot.mismatches);
}

void print_app_counters(const App& app, std::FILE* out) {
  AppCounterValues v{};
  collect_app_counters(app, v);
  std::fputs("app counters:", out);
  bool any = false;
  for (unsigned i = 0; i < static_cast<unsigned>(link::AppCounter::kCount); ++i) {
    if (!v[i]) continue;
    std::fprintf(out, " %s=%u", link::to_string(static_cast<link::AppCounter>(i)), v[i]);
    any = true;
  }
  std::fputs(any ? "\n" : " none\n", out);
}

}  // namespace exo::app
