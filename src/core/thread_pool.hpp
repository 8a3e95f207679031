#pragma once
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace sh {

// A fixed set of worker threads made at start-up. run() hands out task indices to the
// workers and the calling thread and returns when all are done; it never allocates.
class ThreadPool {
 public:
  using Task = void (*)(void* context, int task, int worker);

  explicit ThreadPool(int threads);  // threads >= 1, counting the caller
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  void run(int tasks, Task task, void* context);

  template <typename F>
  void run(int tasks, F& f) {
    run(
        tasks, [](void* c, int t, int w) { (*static_cast<F*>(c))(t, w); }, &f);
  }

 private:
  void work(int worker);
  void drain(int worker);

  std::vector<std::thread> workers_;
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
