// Stub until the emulators and the plant land (issue: sim board).
#include "board.hpp"

namespace exo::board {
namespace {
class NullIo final : public ports::PortIo {
 public:
  std::uint8_t in8(ports::Port) override { return 0; }
  std::uint16_t in16(ports::Port) override { return 0; }
  void out8(ports::Port, std::uint8_t) override {}
  void out16(ports::Port, std::uint16_t) override {}
};
NullIo g_null;
}  // namespace

int Platform::parse_option(int, char**, int, std::FILE*) { return 0; }
void Platform::print_usage(std::FILE*) {}
Status Platform::open(std::FILE*) { return Status::kOk; }
ports::PortIo& Platform::io() { return g_null; }
void Platform::on_tick(std::uint64_t) {}
void Platform::close() {}

}  // namespace exo::board
