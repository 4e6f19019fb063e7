// The image's command line. Parsing is separate from main() so that tests can drive it.
#pragma once
#include <cstdint>
#include <cstdio>

#include "firmware/app/gains.hpp"
#include "firmware/control/force_test.hpp"
#include "firmware/exec/rt_setup.hpp"

namespace exo::app {

struct Options {
  double duration_s = 10.0;  // <= 0: until SIGINT/SIGTERM
  bool duration_given = false;  // --duration was on the command line (else a board may suggest one)
  const char* log = nullptr;    // --log FILE: telemetry CSV
  bool lockstep = false;
  bool lockstep_host = false;  // --lockstep-host: the virtual clock waits for the host (link sync frames)
  bool allow_non_rt = false;
  bool stats = false;
  const char* stats_json = nullptr;
  const char* link = nullptr;  // can:IFACE | serial:DEVICE[@BAUD] | pty
  // --puma-circle MODE: the commissioning test of Fig. 2-14 (the arm tracks a 0.1 m circle at
  // 2 pi rad/s when ACTIVE, instead of following the hand). -1: off, else a CtMode value.
  int puma_circle_mode = -1;
  // --coil-test sine:AMP_N:HZ | chirp:AMP_N:F0_HZ:F1_HZ:S: the coil's commissioning test of
  // Fig. 2-2 (when ACTIVE the coil renders this force instead of the scene).
  control::ForceTestSignal coil_test{};
  // --puma-sine AXIS:AMP_M:HZ: the hand impedance test of Fig. 3-6 to 3-9 (when ACTIVE the tool
  // oscillates along base AXIS x|y|z, computed torque unless --puma-circle names a controller).
  int puma_sine_axis = -1;  // -1: off
  double puma_sine_amp_m = 0.0, puma_sine_hz = 0.0;
  // --gain NAME=VALUE (repeatable): a controller gain lowered for the run (firmware/app/gains.hpp).
  GainOverrides gains{};
  std::uint32_t overrun_streak = 10;
  std::uint32_t stall_ms = 5;  // --stall-ms: the stall fault's bound (docs/safety.md)
  exec::RtOptions rt{};
  bool help = false;
};

enum class ParseResult { kOk, kHelp, kError };

// Board options are offered to the board's Platform first (parse_board: argv index -> consumed,
// 0 = not a board option, -1 = malformed). Errors print a message and the usage to err.
using BoardOptionParser = int (*)(void* ctx, int argc, char** argv, int i, std::FILE* err);
ParseResult parse_args(int argc, char** argv, Options& opt, BoardOptionParser board, void* board_ctx, std::FILE* err);
void print_usage(std::FILE* out, const char* prog);

}  // namespace exo::app
