#pragma once
#include <chrono>
#include <string_view>

// Messages to the service manager (systemd's sd_notify protocol, through libsystemd):
// ready, reloading, stopping, the watchdog's keep-alive and a status line. When the
// process was not started with NOTIFY_SOCKET (no systemd, or not Type=notify) nothing
// is sent. No allocation: each message is formatted on the stack.
namespace sh::platform {

class ServiceNotifier {
 public:
  ServiceNotifier();  // reads the watchdog's timeout (WATCHDOG_USEC, WATCHDOG_PID)
  // How often alive() should be called: half the watchdog's timeout, as
  // sd_watchdog_enabled(3) advises; zero without a watchdog.
  std::chrono::microseconds watchdog_interval() const { return watchdog_interval_; }
  void ready(std::string_view status) const;
  // WATCHDOG=1 when there is a watchdog, and the status line.
  void alive(std::string_view status) const;
  void reloading() const;
  void stopping() const;

 private:
  void send(std::string_view state, std::string_view status) const;

  std::chrono::microseconds watchdog_interval_{0};
};

}  // namespace sh::platform
