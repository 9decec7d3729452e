#include "intra_paths.h"

#include <algorithm>

namespace gs::planner {

std::vector<int> coveringMembers(const Cluster& cluster,
                                 const std::vector<std::vector<std::uint32_t>>& visible, int entry,
                                 int min_new_ises) {
  const int m = static_cast<int>(cluster.viewpoints.size());
  const auto& all = cluster.covered;
  auto local = [&](std::uint32_t ise) {
    return static_cast<std::size_t>(std::lower_bound(all.begin(), all.end(), ise) - all.begin());
  };
  std::vector<char> seen(all.size(), 0);
  std::size_t n_seen = 0;
  auto take = [&](int member) {
    for (std::uint32_t i : visible[cluster.viewpoints[member]]) {
      const std::size_t k = local(i);
      if (k < all.size() && !seen[k]) {
        seen[k] = 1;
        ++n_seen;
      }
    }
  };
  std::vector<int> out = {entry};
  std::vector<char> chosen(m, 0);
  chosen[entry] = 1;
  take(entry);
  while (n_seen < all.size()) {
    int best = -1;
    std::size_t best_new = 0;
    for (int j = 0; j < m; ++j) {
      if (chosen[j]) continue;
      std::size_t fresh = 0;
      for (std::uint32_t i : visible[cluster.viewpoints[j]]) {
        const std::size_t k = local(i);
        fresh += (k < all.size() && !seen[k]) ? 1 : 0;
      }
      if (fresh > best_new) {
        best_new = fresh;
        best = j;
      }
    }
    if (best < 0 || best_new < static_cast<std::size_t>(std::max(min_new_ises, 1))) break;
    chosen[best] = 1;
    out.push_back(best);
    take(best);
  }
  return out;
}

}  // namespace gs::planner
