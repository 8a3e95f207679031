#pragma once
#include <string>

namespace sh::platform {

// Puts the open tty `fd` in raw mode, 8N1, at `baud` (standard or not), hardware flow
// control only when `rtscts`. Throws sh::Error naming `path` and the reason.
void configure_serial(int fd, const std::string& path, int baud, bool rtscts);
// The output baud rate the tty `fd` is set to.
int serial_baud(int fd);
// Whether rates beyond termios's constants can be set here (the kernel's termios2; qemu-user
// does not emulate it).
bool takes_any_baud(int fd);

}  // namespace sh::platform
