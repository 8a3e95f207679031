#pragma once
#include <span>
#include <string>

// The device binary's place in the OS: its memory locked, its CPUs, a real-time priority.
// Each returns what it could not do ("" when done) instead of failing, so a board without
// the rights still runs and says why. Threads made afterwards inherit the CPUs and the
// priority (glibc's default PTHREAD_INHERIT_SCHED), so call these before the pipeline
// and the link start theirs.
namespace sh::platform {

// mlockall, current and future pages, each locked as it is first touched (MCL_ONFAULT:
// thread stacks are not filled in).
std::string lock_memory();
// The calling thread, and the threads it makes afterwards, on `cpus` (sched_setaffinity).
std::string pin_to_cpus(std::span<const int> cpus);
// The calling thread, and the threads it makes afterwards, at SCHED_FIFO `priority` (1..99).
std::string use_realtime_priority(int priority);

}  // namespace sh::platform
