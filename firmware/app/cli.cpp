#include "firmware/app/cli.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "board.hpp"

namespace exo::app {
namespace {

bool parse_double(const char* s, double& out) {
  if (!s || !*s) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (errno != 0 || *end != '\0') return false;
  out = v;
  return true;
}

bool parse_long(const char* s, long lo, long hi, long& out) {
  if (!s || !*s) return false;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s, &end, 10);
  if (errno != 0 || *end != '\0' || v < lo || v > hi) return false;
  out = v;
  return true;
}

}  // namespace

void print_usage(std::FILE* out, const char* prog) {
  std::fprintf(out,
               "usage: %s [options]\n"
               "  exohaptics firmware image (board: %s), a 1 kHz cyclic executive.\n"
               "options:\n"
               "  --duration S        run for S seconds (default 10; 0 = until SIGINT/SIGTERM)\n"
               "  --lockstep          virtual clock: time advances only by ticks (as fast as the CPU can)\n"
               "  --lockstep-host     with --lockstep and --link: each tick waits until the host has acknowledged\n"
               "                      the telemetry sent (sync frames, docs/link.md); sim board only\n"
               "  --allow-non-rt      keep running when a real-time setup step fails\n"
               "  --rt-priority N     SCHED_FIFO priority (default 80)\n"
               "  --cpu N             pin to CPU N\n"
               "  --no-mlock          do not lock memory\n"
               "  --overrun-streak N  overruns in a row that latch the overrun fault (default 10)\n"
               "  --stall-ms N        one tick ending more than N ms late latches the stall fault (default 5)\n"
               "  --link SPEC         host link: can:IFACE | serial:DEVICE[@BAUD] | pty\n"
               "  --stats             print the timing table at exit\n"
               "  --stats-json FILE   write the timing statistics as JSON\n"
               "  --log FILE          write the telemetry as CSV (written outside the tick)\n"
               "  --puma-circle MODE  commissioning (Fig. 2-14): when ACTIVE the PUMA tracks a 0.1 m circle at\n"
               "                      2 pi rad/s with MODE = ct | ct-full | pd | pd-gravity and reports its error\n"
               "                      at exit. THE ARM MOVES BY ITSELF: clear the workspace, nobody at the grip.\n"
               "  --puma-sine AXIS:AMP_M:HZ  commissioning (Fig. 3-6 to 3-9): when ACTIVE the tool oscillates\n"
               "                      along base AXIS (x, y or z), AMP_M 0..0.2 m, HZ 0.05..20, and reports its\n"
               "                      tracking at exit. THE ARM MOVES BY ITSELF.\n"
               "  --coil-test SIGNAL  commissioning (Fig. 2-2): when ACTIVE the coil renders SIGNAL instead of the\n"
               "                      scene: sine:AMP_N:HZ or chirp:AMP_N:F0_HZ:F1_HZ:SECONDS (within the coil's\n"
               "                      limits). THE FINGER IS PUSHED BY ITSELF.\n"
               "  --gain NAME=VALUE   lower a controller gain for the run (0 < VALUE <= its default; repeatable):\n",
               prog, board::kName);
  print_gains(out);
  std::fprintf(out, "  --help              this text\n");
  board::Platform::print_usage(out);
}

// sine:AMP:HZ or chirp:AMP:F0:F1:S, every number finite and in range.
static bool parse_coil_test(const char* s, control::ForceTestSignal& out) {
  if (!s) return false;
  control::ForceTestSignal t{};
  const char* rest = nullptr;
  int want = 0;
  if (std::strncmp(s, "sine:", 5) == 0) {
    t.kind = control::ForceTestSignal::Kind::kSine;
    rest = s + 5;
    want = 2;
  } else if (std::strncmp(s, "chirp:", 6) == 0) {
    t.kind = control::ForceTestSignal::Kind::kChirp;
    rest = s + 6;
    want = 4;
  } else {
    return false;
  }
  double v[4] = {};
  for (int k = 0; k < want; ++k) {
    char* end = nullptr;
    v[k] = std::strtod(rest, &end);
    if (end == rest || !std::isfinite(v[k])) return false;
    if (k + 1 < want && *end != ':') return false;
    if (k + 1 == want && *end != '\0') return false;
    rest = end + 1;
  }
  t.amp_n = v[0];
  t.f0_hz = v[1];
  t.f1_hz = want == 4 ? v[2] : v[1];
  t.duration_s = want == 4 ? v[3] : 1.0;
  if (!(t.amp_n >= 0 && t.amp_n <= 9.4 && t.f0_hz > 0 && t.f0_hz <= 5000 && t.f1_hz > 0 && t.f1_hz <= 5000 &&
        t.duration_s > 0 && t.duration_s <= 1e4))
    return false;
  out = t;
  return true;
}

ParseResult parse_args(int argc, char** argv, Options& opt, BoardOptionParser board, void* board_ctx,
                       std::FILE* err) {
  const char* prog = argc > 0 ? argv[0] : "exohaptics";
  auto fail = [&](const char* what, const char* arg) {
    std::fprintf(err, "%s: %s%s%s\n", prog, what, arg ? ": " : "", arg ? arg : "");
    print_usage(err, prog);
    return ParseResult::kError;
  };
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const char* next = i + 1 < argc ? argv[i + 1] : nullptr;
    auto is = [&](const char* name) { return std::strcmp(a, name) == 0; };
    long l = 0;
    if (is("--help") || is("-h")) {
      opt.help = true;
      print_usage(stdout, prog);
      return ParseResult::kHelp;
    } else if (is("--lockstep")) {
      opt.lockstep = true;
    } else if (is("--lockstep-host")) {
      opt.lockstep_host = true;
    } else if (is("--allow-non-rt")) {
      opt.allow_non_rt = true;
    } else if (is("--stats")) {
      opt.stats = true;
    } else if (is("--no-mlock")) {
      opt.rt.lock_memory = false;
    } else if (is("--duration")) {
      double d = 0;
      if (!parse_double(next, d) || d < 0 || d > 1e7) return fail("--duration needs a number of seconds >= 0", next);
      opt.duration_s = d;
      opt.duration_given = true;
      ++i;
    } else if (is("--rt-priority")) {
      if (!parse_long(next, -1000, 1000, l)) return fail("--rt-priority needs an integer", next);
      opt.rt.priority = static_cast<int>(l);
      ++i;
    } else if (is("--cpu")) {
      if (!parse_long(next, 0, 4096, l)) return fail("--cpu needs a CPU number", next);
      opt.rt.cpu = static_cast<int>(l);
      ++i;
    } else if (is("--overrun-streak")) {
      if (!parse_long(next, 1, 1000000, l)) return fail("--overrun-streak needs an integer >= 1", next);
      opt.overrun_streak = static_cast<std::uint32_t>(l);
      ++i;
    } else if (is("--stall-ms")) {
      if (!parse_long(next, 1, 10000, l)) return fail("--stall-ms needs an integer number of ms, 1..10000", next);
      opt.stall_ms = static_cast<std::uint32_t>(l);
      ++i;
    } else if (is("--stats-json")) {
      if (!next) return fail("--stats-json needs a file name", nullptr);
      opt.stats_json = next;
      ++i;
    } else if (is("--log")) {
      if (!next) return fail("--log needs a file name", nullptr);
      opt.log = next;
      ++i;
    } else if (is("--puma-circle")) {
      if (!next) return fail("--puma-circle needs a controller: ct, ct-full, pd or pd-gravity", nullptr);
      const char* names[] = {"ct", "ct-full", "pd", "pd-gravity"};  // CtMode order
      opt.puma_circle_mode = -1;
      for (int m = 0; m < 4; ++m)
        if (std::strcmp(next, names[m]) == 0) opt.puma_circle_mode = m;
      if (opt.puma_circle_mode < 0) return fail("--puma-circle needs ct, ct-full, pd or pd-gravity", next);
      ++i;
    } else if (is("--puma-sine")) {
      char ax = 0;
      double amp = 0, hz = 0;
      char tail = 0;
      if (!next || std::sscanf(next, "%c:%lf:%lf%c", &ax, &amp, &hz, &tail) != 3 || (ax != 'x' && ax != 'y' && ax != 'z') ||
          !(amp > 0 && amp <= 0.2) || !(hz >= 0.05 && hz <= 20))
        return fail("--puma-sine needs AXIS:AMP_M:HZ (x|y|z, 0 < AMP <= 0.2 m, 0.05 <= HZ <= 20)", next);
      opt.puma_sine_axis = ax - 'x';
      opt.puma_sine_amp_m = amp;
      opt.puma_sine_hz = hz;
      ++i;
    } else if (is("--coil-test")) {
      if (!parse_coil_test(next, opt.coil_test))
        return fail("--coil-test needs sine:AMP_N:HZ or chirp:AMP_N:F0_HZ:F1_HZ:SECONDS (AMP 0..9.4 N, 0 < HZ <= 5000)",
                    next);
      ++i;
    } else if (is("--gain")) {
      if (!parse_gain(next, opt.gains))
        return fail("--gain needs NAME=VALUE with a known NAME and 0 < VALUE <= its default (see --help)", next);
      ++i;
    } else if (is("--link")) {
      if (!next) return fail("--link needs can:IFACE, serial:DEVICE[@BAUD] or pty", nullptr);
      opt.link = next;
      ++i;
    } else {
      const int used = board ? board(board_ctx, argc, argv, i, err) : 0;
      if (used < 0) {
        print_usage(err, prog);
        return ParseResult::kError;
      }
      if (used == 0) return fail("unknown option", a);
      i += used - 1;
    }
  }
  if (opt.lockstep_host && (!opt.lockstep || !opt.link)) return fail("--lockstep-host needs --lockstep and --link", nullptr);
  return ParseResult::kOk;
}

}  // namespace exo::app
