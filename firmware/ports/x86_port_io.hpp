// The x86 port backend: the only code in the firmware that touches real I/O ports.
// open() claims exactly the regions the board declares (ioperm for ports below 0x400; iopl(3)
// only if a region lies above, which the ISA rig never needs) and explains a refusal in plain
// words: missing privilege (EPERM: run as root or grant CAP_SYS_RAWIO) or a kernel/platform
// without port I/O (ENOSYS: not x86, or a container or VM that hides it).
#pragma once
#include <cstdint>
#include <cstdio>
#include <span>

#include "firmware/core/status.hpp"
#include "firmware/ports/port_io.hpp"

namespace exo::ports {

// The privileged calls, behind a seam so that tests can make them fail on purpose.
struct PrivilegeOps {
  int (*ioperm)(unsigned long from, unsigned long num, int turn_on);
  int (*iopl)(int level);
};
namespace detail {
int sys_ioperm(unsigned long from, unsigned long num, int turn_on);  // ENOSYS stubs off x86
int sys_iopl(int level);
}  // namespace detail
// The real system calls.
constexpr PrivilegeOps system_privilege_ops() { return {&detail::sys_ioperm, &detail::sys_iopl}; }

// Ports below this take ioperm(); ports at or above need iopl(3).
inline constexpr unsigned kIopermLimit = 0x400;

class X86PortIo final : public PortIo {
 public:
  // constexpr: a static instance is constant-initialised (no static constructor).
  constexpr X86PortIo() : ops_(system_privilege_ops()) {}
  constexpr explicit X86PortIo(PrivilegeOps ops) : ops_(ops) {}
  ~X86PortIo() override { close(); }
  X86PortIo(const X86PortIo&) = delete;
  X86PortIo& operator=(const X86PortIo&) = delete;

  // Claims every region; on the first refusal releases what it claimed, prints one plain
  // message to `err` naming the card, the ports, the errno and what to do, and returns
  // kNoPermission (EPERM/EACCES), kUnsupported (ENOSYS) or kIoError (anything else).
  Status open(std::span<const Region> regions, std::FILE* err);
  void close();
  bool is_open() const { return open_; }

  // Accesses outside the claimed regions are refused (reads give 0xFF.., writes are dropped)
  // and counted: a driver bug must not reach a port the board did not declare.
  std::uint8_t in8(Port port) override;
  std::uint16_t in16(Port port) override;
  void out8(Port port, std::uint8_t value) override;
  void out16(Port port, std::uint16_t value) override;
  std::uint32_t refused_accesses() const { return refused_; }

 private:
  bool claimed(Port port, unsigned bytes) const;

  PrivilegeOps ops_;
  static constexpr std::size_t kMaxRegions = 8;
  Region regions_[kMaxRegions]{};
  std::size_t n_regions_ = 0;
  bool open_ = false;
  bool used_iopl_ = false;
  std::uint32_t refused_ = 0;
};

// The plain-words explanation of an errno from ioperm/iopl (no trailing newline).
const char* explain_port_errno(int err);

}  // namespace exo::ports
