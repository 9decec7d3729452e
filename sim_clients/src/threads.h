#pragma once
// How many threads "all cores" means for this process.

#include <sched.h>

#include <algorithm>
#include <thread>

namespace gs::sim::detail {

// The affinity mask, not hardware_concurrency(): a container may see many more cores than it
// may use.
inline int usableCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace gs::sim::detail
