#include "platform/service_notify.hpp"

#include <systemd/sd-daemon.h>

#include <cstdio>
#include <ctime>

namespace sh::platform {

ServiceNotifier::ServiceNotifier() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) watchdog_interval_ = std::chrono::microseconds(usec / 2);
}

// Every message also keeps the watchdog quiet, when there is one.
void ServiceNotifier::send(std::string_view state, std::string_view status) const {
  char message[256];
  int n = 0;
  auto line = [&](std::string_view key, std::string_view value) {
    if (value.empty() || n < 0 || n >= int(sizeof message)) return;
    n += std::snprintf(message + n, sizeof message - std::size_t(n), "%s%.*s%.*s", n > 0 ? "\n" : "",
                       static_cast<int>(key.size()), key.data(), static_cast<int>(value.size()), value.data());
  };
  if (watchdog_interval_.count() > 0) line("", "WATCHDOG=1");
  line("", state);
  line("STATUS=", status);
  if (n > 0) sd_notify(0, message);  // a status cut at the buffer's end is still a status
}

void ServiceNotifier::ready(std::string_view status) const {
  send("READY=1", status);
}

void ServiceNotifier::alive(std::string_view status) const {
  send("", status);
}

// systemd 253 and later want the reload's start time beside RELOADING=1; older ones ignore it.
void ServiceNotifier::reloading() const {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  char state[64];
  std::snprintf(state, sizeof state, "RELOADING=1\nMONOTONIC_USEC=%lld",
                static_cast<long long>(now.tv_sec) * 1000000 + now.tv_nsec / 1000);
  send(state, "reloading the configuration");
}

void ServiceNotifier::stopping() const {
  send("STOPPING=1", "stopping");
}

}  // namespace sh::platform
