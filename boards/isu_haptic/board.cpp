// Stub until the x86 port backend lands (issue: drivers).
#include "board.hpp"

namespace exo::board {
namespace {
class NullIo final : public ports::PortIo {
 public:
  std::uint8_t in8(ports::Port) override { return 0xFF; }
  std::uint16_t in16(ports::Port) override { return 0xFFFF; }
  void out8(ports::Port, std::uint8_t) override {}
  void out16(ports::Port, std::uint16_t) override {}
};
NullIo g_null;
}  // namespace

int Platform::parse_option(int, char**, int, std::FILE*) { return 0; }
void Platform::print_usage(std::FILE*) {}
Status Platform::open(std::FILE* err) {
  std::fprintf(err, "isu_haptic: port I/O backend not built yet\n");
  return Status::kUnsupported;
}
ports::PortIo& Platform::io() { return g_null; }
void Platform::close() {}

}  // namespace exo::board
