// The pool's worker threads pinned where a board says, once when the pool is made.
#include <gtest/gtest.h>
#include <sched.h>

#include <array>
#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "core/thread_pool.hpp"

namespace {

// The CPUs this process may use, lowest first.
std::vector<int> allowed_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return {};
  std::vector<int> cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu)
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  return cpus;
}

// The one CPU the calling thread may run on, or -1 when it may run on several.
int only_cpu() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0 || CPU_COUNT(&set) != 1) return -1;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu)
    if (CPU_ISSET(cpu, &set)) return cpu;
  return -1;
}

// The calling thread's CPUs, given back when the test ends.
class KeptAffinity {
 public:
  KeptAffinity() { sched_getaffinity(0, sizeof set_, &set_); }
  ~KeptAffinity() { sched_setaffinity(0, sizeof set_, &set_); }
  KeptAffinity(const KeptAffinity&) = delete;
  KeptAffinity& operator=(const KeptAffinity&) = delete;

 private:
  cpu_set_t set_{};
};

TEST(ThreadPool, PinsEachWorkerToItsCpu) {
  const std::vector<int> allowed = allowed_cpus();
  if (allowed.size() < 2) GTEST_SKIP() << "one CPU: a pinned worker is not told from an unpinned one";
  const KeptAffinity kept;
  // Worker i on cpus[i % 2]: the caller (worker 0) and worker 2 on the first, 1 and 3 on
  // the second.
  const std::array<int, 2> cpus{allowed[0], allowed[1]};
  const std::string first = std::to_string(cpus[0]), second = std::to_string(cpus[1]);
  sh::ThreadPool pool(4, cpus);
  EXPECT_FALSE(pool.refused_a_pin());
  EXPECT_EQ(pool.placement(), "worker 0 on CPU " + first + ", worker 1 on CPU " + second + ", worker 2 on CPU " +
                                  first + ", worker 3 on CPU " + second);
  std::array<std::atomic<int>, 4> seen{-2, -2, -2, -2};
  auto task = [&](int, int worker) {
    seen[static_cast<std::size_t>(worker)] = only_cpu();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // every worker gets a task
  };
  pool.run(16, task);
  for (std::size_t w = 0; w < seen.size(); ++w) EXPECT_EQ(seen[w].load(), cpus[w % 2]) << "worker " << w;
}

TEST(ThreadPool, ARefusedPinIsNamedNotFatal) {
  const KeptAffinity kept;
  const std::array<int, 1> missing{4000};
  sh::ThreadPool pool(2, missing);
  EXPECT_TRUE(pool.refused_a_pin());
  EXPECT_EQ(pool.placement(),
            "worker 0 not on CPU 4000 (CPU 4000 does not exist), worker 1 not on CPU 4000 (CPU 4000 does not exist)");
  int done = 0;
  auto task = [&](int, int) { ++done; };
  pool.run(1, task);
  EXPECT_EQ(done, 1);
}

TEST(ThreadPool, UnpinnedWithoutCpus) {
  sh::ThreadPool pool(3);
  EXPECT_EQ(pool.placement(), "");
  EXPECT_FALSE(pool.refused_a_pin());
}

}  // namespace
