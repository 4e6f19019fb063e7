// hapticctl: the host tool. Sub-commands are listed in kCommands (one cmd_<name>.cpp each).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>

#include "host_tools/hapticctl/cli_globals.hpp"
#include "host_tools/hapticctl/commands.hpp"
#include "host_tools/hapticctl/link_client.hpp"

namespace hapticctl {
// Declarations of the sub-commands (definitions in cmd_*.cpp).
int cmd_stability(int argc, char** argv);
int cmd_dynamics(int argc, char** argv);
int cmd_rootlocus(int argc, char** argv);
int cmd_plot(int argc, char** argv);
int cmd_push(int argc, char** argv);
int cmd_check(int argc, char** argv);
int cmd_stream(int argc, char** argv);
int cmd_log(int argc, char** argv);
int cmd_status(int argc, char** argv);
int cmd_nmt(int argc, char** argv);
int cmd_sdo(int argc, char** argv);
int cmd_eds(int argc, char** argv);
int cmd_od_table(int argc, char** argv);
}  // namespace hapticctl

namespace {

const hapticctl::Command kCommands[] = {
    {"push", &hapticctl::cmd_push, "SCENE [--no-check]: check a scene file, upload it, print the firmware's verdict"},
    {"check", &hapticctl::cmd_check, "SCENE: parse and check a scene file offline"},
    {"stream", &hapticctl::cmd_stream, "SOURCE [--rate HZ] [--duration S] [--csv FILE]: stream surface positions"},
    {"log", &hapticctl::cmd_log, "[--csv FILE] [--duration S]: telemetry as CSV (with units) or live lines"},
    {"status", &hapticctl::cmd_status, "state, faults, scene, timing statistics and link counters"},
    {"nmt", &hapticctl::cmd_nmt, "start|stop|preop|reset|reset-comm"},
    {"sdo", &hapticctl::cmd_sdo, "read INDEX[:SUB] | write INDEX[:SUB] VALUE: any object (INDEX hex)"},
    {"eds", &hapticctl::cmd_eds, "[--board NAME]: the CiA 306 EDS of the object dictionary, to stdout"},
    {"od-table", &hapticctl::cmd_od_table, "the object table of docs/link.md (markdown), to stdout"},
    {"help", nullptr, "this text"},
    {"stability", hapticctl::cmd_stability, "stability limits of a scene file or a wall (--k --b) [--json]"},
    {"rootlocus", &hapticctl::cmd_rootlocus, "root locus of a section 4.3 admittance (--model 4.19|4.20|4.24) [--csv] [--json]"},
    {"dynamics", &hapticctl::cmd_dynamics, "PUMA 560 model torques, H, C qd, G at a state"},
    {"plot", &hapticctl::cmd_plot, "CSV [--png FILE] [--panel COLS]... [--from S] [--to S]: telemetry charts as a PNG"},
};

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: hapticctl [--link SPEC] [--json] COMMAND [args]\n"
               "  --link serial:PATH[@BAUD] | can:IFACE  [,node=N][,host=N]  (default $HAPTICCTL_LINK;\n"
               "         for the image's --link pty use serial:<the path it printed>)\n"
               "  --json  machine-readable output\ncommands:\n");
  for (const auto& c : kCommands) std::fprintf(out, "  %-8s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  auto& g = hapticctl::globals();
  if (const char* env = std::getenv("HAPTICCTL_LINK")) g.link = env;
  int i = 1;
  for (; i < argc && argv[i][0] == '-'; ++i) {
    if (!std::strcmp(argv[i], "--link") && i + 1 < argc) g.link = argv[++i];
    else if (!std::strcmp(argv[i], "--json")) g.json = true;
    else if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      usage(stdout);
      return 0;
    } else {
      std::fprintf(stderr, "hapticctl: unknown option '%s'\n", argv[i]);
      usage(stderr);
      return 2;
    }
  }
  if (i >= argc) {
    usage(stderr);
    return 2;
  }
  if (!std::strcmp(argv[i], "help")) {
    usage(stdout);
    return 0;
  }
  for (const auto& c : kCommands) {
    if (c.fn && !std::strcmp(argv[i], c.name)) {
      try {
        return c.fn(argc - i, argv + i);
      } catch (const hapticctl::Interrupted&) {
        std::fprintf(stderr, "hapticctl %s: interrupted (goodbye sent, the rig's state unchanged)\n", c.name);
        return 130;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "hapticctl %s: %s\n", c.name, e.what());
        return 1;
      }
    }
  }
  std::fprintf(stderr, "hapticctl: unknown command '%s'\n", argv[i]);
  usage(stderr);
  return 2;
}
