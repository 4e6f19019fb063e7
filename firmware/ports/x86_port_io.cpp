#include "firmware/ports/x86_port_io.hpp"

#include <cerrno>

#if defined(__x86_64__) || defined(__i386__)
#include <sys/io.h>
#define EXO_HAVE_PORT_IO 1
#else
#define EXO_HAVE_PORT_IO 0
#endif

namespace exo::ports {
namespace detail {
#if EXO_HAVE_PORT_IO
int sys_ioperm(unsigned long from, unsigned long num, int on) { return ::ioperm(from, num, on); }
int sys_iopl(int level) { return ::iopl(level); }
#else
int sys_ioperm(unsigned long, unsigned long, int) {
  errno = ENOSYS;
  return -1;
}
int sys_iopl(int) {
  errno = ENOSYS;
  return -1;
}
#endif
}  // namespace detail

namespace {
const char* errno_name(int e) {
  switch (e) {
    case EPERM: return "EPERM";
    case EACCES: return "EACCES";
    case ENOSYS: return "ENOSYS";
    case EINVAL: return "EINVAL";
    case ENOMEM: return "ENOMEM";
    default: return "errno";
  }
}
}  // namespace

const char* explain_port_errno(int e) {
  switch (e) {
    case EPERM:
    case EACCES:
      return "permission denied: port I/O needs root or the CAP_SYS_RAWIO capability "
             "(run as root, or: setcap cap_sys_rawio+ep on the image)";
    case ENOSYS:
      return "this kernel or platform has no port I/O (not x86, or a container or virtual machine "
             "that does not provide ioperm/iopl); run on the rig's x86 PC";
    case EINVAL:
      return "the kernel refused the port range (outside what ioperm allows)";
    default:
      return "the kernel refused port access";
  }
}

Status X86PortIo::open(std::span<const Region> regions, std::FILE* err) {
  close();
  if (regions.size() > kMaxRegions) {
    std::fprintf(err, "port I/O: %zu regions declared, at most %zu supported\n", regions.size(), kMaxRegions);
    return Status::kBadArgument;
  }
  for (const Region& r : regions) {
    const unsigned last = static_cast<unsigned>(r.base) + r.extent - 1u;
    int rc = 0;
    if (last < kIopermLimit) {
      rc = ops_.ioperm(r.base, r.extent, 1);
    } else if (!used_iopl_) {
      rc = ops_.iopl(3);  // above 0x3FF only iopl reaches; it opens every port, so say so
      if (rc == 0) {
        used_iopl_ = true;
        std::fprintf(err, "port I/O: %s at 0x%04x lies above 0x3ff: using iopl(3), which opens all ports\n", r.card,
                     r.base);
      }
    }
    if (rc != 0) {
      const int e = errno;
      std::fprintf(err, "port I/O: cannot claim ports 0x%03x-0x%03x for %s: %s (%s)\n", r.base, last, r.card,
                   explain_port_errno(e), errno_name(e));
      close();
      if (e == EPERM || e == EACCES) return Status::kNoPermission;
      if (e == ENOSYS) return Status::kUnsupported;
      return Status::kIoError;
    }
    regions_[n_regions_++] = r;
  }
  open_ = true;
  return Status::kOk;
}

void X86PortIo::close() {
  for (std::size_t i = 0; i < n_regions_; ++i) {
    const Region& r = regions_[i];
    if (static_cast<unsigned>(r.base) + r.extent - 1u < kIopermLimit) (void)ops_.ioperm(r.base, r.extent, 0);
  }
  if (used_iopl_) (void)ops_.iopl(0);
  used_iopl_ = false;
  n_regions_ = 0;
  open_ = false;
}

bool X86PortIo::claimed(Port port, unsigned bytes) const {
  if (!open_) return false;
  for (std::size_t i = 0; i < n_regions_; ++i) {
    const unsigned b = regions_[i].base, e = b + regions_[i].extent;
    if (port >= b && port + bytes <= e) return true;
  }
  return false;
}

#if EXO_HAVE_PORT_IO
std::uint8_t X86PortIo::in8(Port port) {
  if (!claimed(port, 1)) return ++refused_, std::uint8_t{0xFF};
  return ::inb(port);
}
std::uint16_t X86PortIo::in16(Port port) {
  if (!claimed(port, 2)) return ++refused_, std::uint16_t{0xFFFF};
  return ::inw(port);
}
void X86PortIo::out8(Port port, std::uint8_t value) {
  if (!claimed(port, 1)) {
    ++refused_;
    return;
  }
  ::outb(value, port);
}
void X86PortIo::out16(Port port, std::uint16_t value) {
  if (!claimed(port, 2)) {
    ++refused_;
    return;
  }
  ::outw(value, port);
}
#else
std::uint8_t X86PortIo::in8(Port) { return ++refused_, std::uint8_t{0xFF}; }
std::uint16_t X86PortIo::in16(Port) { return ++refused_, std::uint16_t{0xFFFF}; }
void X86PortIo::out8(Port, std::uint8_t) { ++refused_; }
void X86PortIo::out16(Port, std::uint16_t) { ++refused_; }
#endif

}  // namespace exo::ports
