#include "platform/realtime.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace sh::platform {
namespace {

std::string errno_text(const char* call, const char* hint) {
  return std::string(call) + ": " + std::strerror(errno) + (errno == EPERM ? hint : "");
}

}  // namespace

std::string lock_memory() {
  if (::mlockall(MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT) == 0) return "";
  return errno_text("mlockall", " (needs CAP_IPC_LOCK, or LimitMEMLOCK=infinity in the service)");
}

std::string pin_to_cpus(std::span<const int> cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (const int cpu : cpus) {
    if (cpu < 0 || cpu >= CPU_SETSIZE) return "CPU " + std::to_string(cpu) + " does not exist";
    CPU_SET(cpu, &set);
  }
  if (::sched_setaffinity(0, sizeof set, &set) == 0) return "";
  return errno_text("sched_setaffinity", "");
}

std::string use_realtime_priority(int priority) {
  const sched_param p{priority};
  if (::sched_setscheduler(0, SCHED_FIFO, &p) == 0) return "";
  return errno_text("sched_setscheduler(SCHED_FIFO)", " (needs CAP_SYS_NICE, or LimitRTPRIO in the service)");
}

}  // namespace sh::platform
