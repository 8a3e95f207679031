#include "core/thread_pool.hpp"

#include <pthread.h>
#include <sched.h>

#include <cstring>

namespace sh {
namespace {

// "" when done, else why not.
std::string pin_thread(pthread_t thread, int cpu) {
  if (cpu < 0 || cpu >= CPU_SETSIZE) return "CPU " + std::to_string(cpu) + " does not exist";
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  const int error = ::pthread_setaffinity_np(thread, sizeof set, &set);
  return error == 0 ? "" : std::string("pthread_setaffinity_np: ") + std::strerror(error);
}

}  // namespace

ThreadPool::ThreadPool(int threads, std::span<const int> cpus) {
  for (int w = 1; w < threads; ++w) workers_.emplace_back([this, w] { work(w); });
  if (!cpus.empty())
    for (int w = 0; w < size(); ++w) pin(w, cpus[static_cast<std::size_t>(w) % cpus.size()]);
}

void ThreadPool::pin(int worker, int cpu) {
  const pthread_t thread =
      worker == 0 ? ::pthread_self() : workers_[static_cast<std::size_t>(worker) - 1].native_handle();
  const std::string failed = pin_thread(thread, cpu);
  refused_a_pin_ = refused_a_pin_ || !failed.empty();
  if (!placement_.empty()) placement_ += ", ";
  placement_ += "worker " + std::to_string(worker) + (failed.empty() ? " on CPU " : " not on CPU ") +
                std::to_string(cpu) + (failed.empty() ? "" : " (" + failed + ")");
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::drain(int worker) {
  for (int t = next_.fetch_add(1); t < tasks_; t = next_.fetch_add(1)) task_(context_, t, worker);
}

void ThreadPool::run(int tasks, Task task, void* context) {
  if (workers_.empty() || tasks <= 1) {
    for (int t = 0; t < tasks; ++t) task(context, t, 0);
    return;
  }
  {
    std::lock_guard lock(mutex_);
    task_ = task;
    context_ = context;
    tasks_ = tasks;
    next_ = 0;
    busy_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  wake_.notify_all();
  drain(0);
  std::unique_lock lock(mutex_);
  done_.wait(lock, [this] { return busy_ == 0; });
}

void ThreadPool::work(int worker) {
  unsigned seen = 0;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    drain(worker);
    std::lock_guard lock(mutex_);
    if (--busy_ == 0) done_.notify_one();
  }
}

}  // namespace sh
