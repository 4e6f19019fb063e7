// hapticctl: the host tool. Sub-commands are listed in kCommands (one cmd_<name>.cpp each).
#include <cstdio>
#include <cstring>

#include "host_tools/hapticctl/commands.hpp"

namespace hapticctl {
// Declarations of the sub-commands (definitions in cmd_*.cpp).
int cmd_stability(int argc, char** argv);
int cmd_dynamics(int argc, char** argv);
}  // namespace hapticctl

namespace {

const hapticctl::Command kCommands[] = {
    {"help", nullptr, "this text"},
    {"stability", hapticctl::cmd_stability, "stability limits of a scene file or a wall (--k --b) [--json]"},
    {"dynamics", &hapticctl::cmd_dynamics, "PUMA 560 model torques, H, C qd, G at a state"},
};

void usage(std::FILE* out) {
  std::fprintf(out, "usage: hapticctl [--link SPEC] [--json] COMMAND [args]\ncommands:\n");
  for (const auto& c : kCommands) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  if (!std::strcmp(argv[1], "help") || !std::strcmp(argv[1], "--help")) {
    usage(stdout);
    return 0;
  }
  for (const auto& c : kCommands) {
    if (c.fn && !std::strcmp(argv[1], c.name)) return c.fn(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "hapticctl: unknown command '%s'\n", argv[1]);
  usage(stderr);
  return 2;
}
