#pragma once
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

namespace sh {

// A fixed set of worker threads made at start-up. run() hands out task indices to the
// workers and the calling thread and returns when all are done; it never allocates.
class ThreadPool {
 public:
  using Task = void (*)(void* context, int task, int worker);

  // threads >= 1, counting the caller (worker 0). With `cpus`, worker i is pinned to
  // cpus[i % cpus.size()] once, here: the caller too, and so the threads it makes later.
  explicit ThreadPool(int threads, std::span<const int> cpus = {});
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  // Where the workers were pinned ("worker 0 on CPU 2, worker 1 on CPU 3"), a refusal
  // named with its reason; empty without `cpus`.
  const std::string& placement() const { return placement_; }
  bool refused_a_pin() const { return refused_a_pin_; }
  void run(int tasks, Task task, void* context);

  template <typename F>
  void run(int tasks, F& f) {
    run(
        tasks, [](void* c, int t, int w) { (*static_cast<F*>(c))(t, w); }, &f);
  }

 private:
  void work(int worker);
  void pin(int worker, int cpu);
  void drain(int worker);

  std::vector<std::thread> workers_;
  std::string placement_;
  bool refused_a_pin_ = false;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  Task task_ = nullptr;
  void* context_ = nullptr;
  int tasks_ = 0;
  std::atomic<int> next_{0};
  int busy_ = 0;
  unsigned generation_ = 0;
  bool stop_ = false;
};

}  // namespace sh
