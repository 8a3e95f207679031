#include "platform/serial_port.hpp"

#include <termios.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "core/error.hpp"

namespace sh::platform {

// serial_baud_linux.cpp: the speeds termios has no constant for (it needs the kernel's
// termios2, whose header clashes with <termios.h>).
void set_custom_baud(int fd, const std::string& path, int baud);
int custom_baud(int fd);  // -1 where the kernel (or qemu-user) has no termios2

namespace {

constexpr std::pair<int, speed_t> speeds[] = {
    {1200, B1200},       {2400, B2400},       {4800, B4800},       {9600, B9600},       {19200, B19200},
    {38400, B38400},     {57600, B57600},     {115200, B115200},   {230400, B230400},   {460800, B460800},
    {500000, B500000},   {576000, B576000},   {921600, B921600},   {1000000, B1000000}, {1152000, B1152000},
    {1500000, B1500000}, {2000000, B2000000}, {3000000, B3000000}, {4000000, B4000000}};

speed_t standard_speed(int baud) {
  for (const auto& [rate, speed] : speeds)
    if (rate == baud) return speed;
  return B0;
}

[[noreturn]] void fail(const std::string& path, const char* what) {
  throw Error("serial " + path + ": " + what + ": " + std::strerror(errno));
}

}  // namespace

void configure_serial(int fd, const std::string& path, int baud, bool rtscts) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) fail(path, "not a serial port");
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
  if (rtscts) t.c_cflag |= CRTSCTS;
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  const speed_t speed = standard_speed(baud);
  if (speed != B0 && (cfsetispeed(&t, speed) != 0 || cfsetospeed(&t, speed) != 0)) fail(path, "baud rate");
  if (tcsetattr(fd, TCSANOW, &t) != 0) fail(path, "setting raw mode");
  if (speed == B0) set_custom_baud(fd, path, baud);
}

bool takes_any_baud(int fd) {
  return custom_baud(fd) > 0;
}

int serial_baud(int fd) {
  if (const int baud = custom_baud(fd); baud > 0) return baud;
  termios t{};
  if (tcgetattr(fd, &t) != 0) return -1;
  for (const auto& [rate, speed] : speeds)
    if (speed == cfgetospeed(&t)) return rate;
  return -1;
}

}  // namespace sh::platform
