#include "gs/server/thread_pool.h"

namespace gs::server {

ThreadPool::ThreadPool(int threads) {
  // The caller works too, so n threads of parallelism need n - 1 workers.
  for (int i = 1; i < threads; ++i) threads_.emplace_back([this] { workerLoop(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  for (auto& t : threads_) t.join();
}

void ThreadPool::drain() {
  std::unique_lock lock(mutex_);
  while (body_ && next_ < count_) {
    const std::size_t i = next_++;
    const auto* body = body_;
    lock.unlock();
    (*body)(i);
    lock.lock();
    if (++finished_ == count_) done_cv_.notify_all();
  }
}

void ThreadPool::workerLoop() {
  uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || (generation_ != seen && body_); });
      if (stop_) return;
      seen = generation_;
    }
    drain();
  }
}

void ThreadPool::parallelFor(std::size_t count, const std::function<void(std::size_t)>& body) {
  if (count == 0) return;
  if (threads_.empty() || count == 1) {
    for (std::size_t i = 0; i < count; ++i) body(i);
    return;
  }
  {
    std::lock_guard lock(mutex_);
    body_ = &body;
    count_ = count;
    next_ = 0;
    finished_ = 0;
    ++generation_;
  }
  cv_.notify_all();
  drain();
  std::unique_lock lock(mutex_);
  done_cv_.wait(lock, [&] { return finished_ == count_; });
  body_ = nullptr;
}

}  // namespace gs::server
