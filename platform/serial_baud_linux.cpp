// The kernel's termios2 (BOTHER): any baud rate the UART's clock can make.
#include <asm/termbits.h>
#include <sys/ioctl.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "core/error.hpp"

namespace sh::platform {

void set_custom_baud(int fd, const std::string& path, int baud) {
  termios2 t{};
  if (ioctl(fd, TCGETS2, &t) != 0) throw Error("serial " + path + ": reading its settings: " + std::strerror(errno));
  t.c_cflag &= ~CBAUD;
  t.c_cflag |= BOTHER;
  t.c_cflag &= ~(CBAUD << IBSHIFT);
  t.c_cflag |= BOTHER << IBSHIFT;
  t.c_ispeed = t.c_ospeed = static_cast<speed_t>(baud);
  if (ioctl(fd, TCSETS2, &t) != 0)
    throw Error("serial " + path + ": " + std::to_string(baud) + " baud: " + std::strerror(errno));
}

int custom_baud(int fd) {
  termios2 t{};
  return ioctl(fd, TCGETS2, &t) == 0 ? static_cast<int>(t.c_ospeed) : -1;
}

}  // namespace sh::platform
