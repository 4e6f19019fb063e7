// Port I/O as the drivers see it: 8- and 16-bit in/out at an ISA port address.
// Backends: the x86 backend (ports/x86_port_io.*) on the rig, the register-level emulators on
// the sim board, and the scripted mock in tests. Nothing else touches ports.
#pragma once
#include <cstdint>

namespace exo::ports {

using Port = std::uint16_t;

class PortIo {
 public:
  virtual ~PortIo() = default;
  virtual std::uint8_t in8(Port port) = 0;
  virtual std::uint16_t in16(Port port) = 0;
  virtual void out8(Port port, std::uint8_t value) = 0;
  virtual void out16(Port port, std::uint16_t value) = 0;
};

// An I/O region a board declares for one card (base address and extent in bytes).
struct Region {
  Port base;
  std::uint16_t extent;
  const char* card;
};

}  // namespace exo::ports
