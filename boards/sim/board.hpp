// sim board: the same rig, every card emulated at register level over a physics plant.
// The app sees exactly the interface of boards/isu_haptic/board.hpp.
#pragma once
#include <cstdint>
#include <cstdio>

#include "firmware/core/status.hpp"
#include "firmware/ports/port_io.hpp"

namespace exo::board {

inline constexpr const char* kName = "sim";

class Platform {
 public:
  int parse_option(int argc, char** argv, int i, std::FILE* err);
  static void print_usage(std::FILE* out);
  Status open(std::FILE* err);
  ports::PortIo& io();
  // Advances the plant to now_ns with the DAC outputs held (zero-order hold).
  void on_tick(std::uint64_t now_ns);
  void close();
};

}  // namespace exo::board
