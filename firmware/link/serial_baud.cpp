// Any baud rate on Linux: termios2 with BOTHER. Kept in its own file because <asm/termbits.h>
// and glibc's <termios.h> both define struct termios.
#include <asm/termbits.h>
#include <sys/ioctl.h>

#include <cstdint>

namespace exo::link::detail {

bool set_any_baud(int fd, std::uint32_t baud) {
  struct termios2 t {};
  if (ioctl(fd, TCGETS2, &t) != 0) return false;
  t.c_cflag &= ~static_cast<tcflag_t>(CBAUD);
  t.c_cflag |= BOTHER;
  t.c_ispeed = baud;
  t.c_ospeed = baud;
  return ioctl(fd, TCSETS2, &t) == 0;
}

}  // namespace exo::link::detail
