// Minimal fork-join helper: runs f(thread, begin, end) on contiguous chunks of [0, n).
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace gs::mapping {

// Threads worth using for `items` of work, at most `max_threads`: one per `min_per_thread` items.
// Waking a second vCPU costs ~50 µs on the 2-vCPU VMs we run on, so a stage splits only when
// each thread gets a few times that in work (callers size `min_per_thread` from measurements).
inline int threadsFor(std::size_t items, std::size_t min_per_thread, int max_threads) {
  const std::size_t useful = items / std::max<std::size_t>(1, min_per_thread);
  return static_cast<int>(
      std::clamp<std::size_t>(useful, 1, static_cast<std::size_t>(std::max(1, max_threads))));
}

template <typename F>
void parallelFor(std::size_t n, int num_threads, F&& f) {
  const std::size_t threads =
      std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(num_threads), n));
  if (threads <= 1) {
    f(0, std::size_t{0}, n);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  const std::size_t chunk = (n + threads - 1) / threads;
  for (std::size_t t = 1; t < threads; ++t) {
    const std::size_t begin = std::min(n, t * chunk);
    const std::size_t end = std::min(n, begin + chunk);
    pool.emplace_back([&f, t, begin, end] { f(static_cast<int>(t), begin, end); });
  }
  f(0, std::size_t{0}, std::min(n, chunk));
  for (auto& th : pool) th.join();
}

}  // namespace gs::mapping
