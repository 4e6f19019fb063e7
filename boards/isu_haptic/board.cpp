// isu_haptic board: the real rig through the x86 port backend. It claims exactly the cards'
// regions declared in rig.hpp and nothing else.
#include "board.hpp"

#include "firmware/ports/x86_port_io.hpp"
#include "firmware/rig/rig.hpp"

namespace exo::board {
namespace {
constinit ports::X86PortIo g_ports;  // constant-initialised: no static constructor runs code
}  // namespace

int Platform::parse_option(int, char**, int, std::FILE*) { return 0; }

void Platform::print_usage(std::FILE* out) {
  std::fprintf(out, "board isu_haptic: the ISU rig by ISA port I/O (needs root or CAP_SYS_RAWIO on x86);\n");
  std::fprintf(out, "  cards claimed:");
  for (const auto& r : rig::kRegions) std::fprintf(out, " %s@0x%03x", r.card, r.base);
  std::fprintf(out, "\n");
}

Status Platform::open(std::FILE* err) {
  const Status s = g_ports.open(rig::kRegions, err);
  if (s != Status::kOk) {
    std::fprintf(err, "isu_haptic: port I/O is not available (%s); nothing was written to the cards\n", to_string(s));
  }
  return s;
}

ports::PortIo& Platform::io() { return g_ports; }

void Platform::close() { g_ports.close(); }

}  // namespace exo::board
