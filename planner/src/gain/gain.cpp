#include "gs/planner/gain/gain.h"

#include <algorithm>
#include <cmath>

namespace gs::planner {

IseIndex::IseIndex(std::span<const IseInput> ises, double cell_size)
    : ises_(ises), cell_(cell_size > 0.0 ? cell_size : 1.0) {
  std::vector<std::pair<mapping::Index3, std::uint32_t>> keyed;
  keyed.reserve(ises.size());
  for (std::uint32_t i = 0; i < ises.size(); ++i) {
    if (!isFinite(ises[i].position_W)) continue;
    const Eigen::Vector3d& p = ises[i].position_W;
    keyed.emplace_back(mapping::Index3(static_cast<int>(std::floor(p.x() / cell_)),
                                       static_cast<int>(std::floor(p.y() / cell_)),
                                       static_cast<int>(std::floor(p.z() / cell_))),
                       i);
  }
  const mapping::Index3Less less;
  std::sort(keyed.begin(), keyed.end(), [&](const auto& a, const auto& b) {
    if (less(a.first, b.first)) return true;
    if (less(b.first, a.first)) return false;
    return a.second < b.second;
  });
  for (std::size_t k = 0; k < keyed.size(); ++k) {
    order_.push_back(keyed[k].second);
    if (cells_.empty() || cells_.back().key != keyed[k].first) {
      cells_.push_back(
          {keyed[k].first, static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k)});
    }
    cells_.back().end = static_cast<std::uint32_t>(k + 1);
  }
}

const IseIndex::Cell* IseIndex::find(const mapping::Index3& key) const {
  const mapping::Index3Less less;
  const auto it =
      std::lower_bound(cells_.begin(), cells_.end(), key,
                       [&](const Cell& c, const mapping::Index3& k) { return less(c.key, k); });
  return (it != cells_.end() && it->key == key) ? &*it : nullptr;
}

std::vector<std::vector<std::uint32_t>> visibleIses(const PlannerMap& map,
                                                    std::span<const IseInput> ises,
                                                    std::span<const Pose4> poses,
                                                    const GainConfig& config,
                                                    const ParallelFor& parallel_for) {
  std::vector<std::vector<std::uint32_t>> out(poses.size());
  if (ises.empty() || poses.empty() || !config.camera.valid()) return out;
  const IseIndex index(ises, std::max(1.0, 0.5 * config.camera.max_range));
  runParallel(parallel_for, poses.size(), [&](std::size_t q) {
    const Pose4& pose = poses[q];
    if (!isFinite(pose.position_W) || !std::isfinite(pose.yaw)) return;
    std::vector<std::uint32_t>& seen = out[q];
    index.forEachWithin(pose.position_W, config.camera.max_range, [&](std::uint32_t i) {
      if (!config.camera.sees(pose, ises[i].position_W, config.fov_margin_deg)) return;
      if (!map.isLineOfSightClear(pose.position_W, ises[i].voxel)) return;
      seen.push_back(i);
    });
    std::sort(seen.begin(), seen.end());
  });
  return out;
}

std::size_t unionSize(std::span<const std::vector<std::uint32_t>* const> sets) {
  std::vector<std::uint32_t> all;
  for (const auto* s : sets) all.insert(all.end(), s->begin(), s->end());
  std::sort(all.begin(), all.end());
  return static_cast<std::size_t>(std::unique(all.begin(), all.end()) - all.begin());
}

}  // namespace gs::planner
