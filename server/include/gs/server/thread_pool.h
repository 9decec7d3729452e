#pragma once
// A fixed pool of worker threads lent to the planner (which owns none) as a parallel-for.

#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace gs::server {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // Runs body(i) for i in [0, count) on the pool and the calling thread; returns when all
  // are done. Not re-entrant: one parallelFor at a time.
  void parallelFor(std::size_t count, const std::function<void(std::size_t)>& body);

  // The same, as the std::function the planner takes.
  std::function<void(std::size_t, const std::function<void(std::size_t)>&)> asParallelFor() {
    return [this](std::size_t n, const std::function<void(std::size_t)>& body) {
      parallelFor(n, body);
    };
  }

 private:
  void workerLoop();
  void drain();

  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::condition_variable done_cv_;
  const std::function<void(std::size_t)>* body_ = nullptr;
  std::size_t count_ = 0;
  std::size_t next_ = 0;
  std::size_t finished_ = 0;
  uint64_t generation_ = 0;
  bool stop_ = false;
};

}  // namespace gs::server
