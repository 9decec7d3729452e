#include "round_cache.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace gs::planner {
namespace {

// Rounds an entry may go unused before it is dropped: ISEs held by a UAV for a while come back
// to the round when it has flown its plan; poses rarely recur once the map moved on.
constexpr std::uint64_t kViewpointIdleRounds = 50;
constexpr std::uint64_t kPoseIdleRounds = 5;

// Changed blocks bucketed into cubes of side `cell` so an entry looks at the blocks of the 27
// cubes around it instead of at every changed block.
class ChangedBlocks {
 public:
  ChangedBlocks(std::span<const mapping::BlockIndex> blocks, double block_size, double reach)
      : block_size_(block_size), cell_(std::max(reach, block_size)) {
    for (const auto& b : blocks) {
      const Eigen::Vector3d lo = b.cast<double>() * block_size;
      cells_[cellOf(lo + Eigen::Vector3d::Constant(0.5 * block_size))].push_back(lo);
    }
  }
  bool empty() const { return cells_.empty(); }

  // True when some changed block lies within `reach` of p_W (reach <= the constructor's).
  bool near(const Eigen::Vector3d& p_W, double reach) const {
    const mapping::Index3 c = cellOf(p_W);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(c + mapping::Index3(dx, dy, dz));
          if (it == cells_.end()) continue;
          for (const Eigen::Vector3d& lo : it->second) {
            const Eigen::Vector3d hi = lo + Eigen::Vector3d::Constant(block_size_);
            const Eigen::Vector3d d = (lo - p_W).cwiseMax(p_W - hi).cwiseMax(0.0);
            if (d.norm() <= reach) return true;
          }
        }
    return false;
  }

 private:
  // A block whose centre lies two cubes away is farther than one cube side minus half a block
  // diagonal, hence the cube side of at least reach + block size.
  mapping::Index3 cellOf(const Eigen::Vector3d& p) const {
    const double s = cell_ + block_size_;
    return mapping::Index3(static_cast<int>(std::floor(p.x() / s)),
                           static_cast<int>(std::floor(p.y() / s)),
                           static_cast<int>(std::floor(p.z() / s)));
  }
  double block_size_;
  double cell_;
  std::unordered_map<mapping::Index3, std::vector<Eigen::Vector3d>, mapping::Index3Hash> cells_;
};

bool sameBits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0;
}

bool sameInput(const IseInput& a, const IseInput& b) {
  return a.voxel == b.voxel && sameBits(a.position_W, b.position_W) && sameBits(a.n_v, b.n_v) &&
         sameBits(a.frontier_W, b.frontier_W);
}

template <class Map>
void evictIdle(Map& map, std::uint64_t round, std::uint64_t idle) {
  for (auto it = map.begin(); it != map.end();) {
    it = round - it->second.last_used > idle ? map.erase(it) : std::next(it);
  }
}

}  // namespace

bool RoundCache::PoseKey::operator==(const PoseKey& o) const {
  static_assert(sizeof(PoseKey) == 4 * sizeof(double), "PoseKey must have no padding");
  return std::memcmp(this, &o, sizeof(PoseKey)) == 0;
}

std::size_t RoundCache::PoseKeyHash::operator()(const PoseKey& k) const {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the four doubles' bits
  unsigned char bytes[4 * sizeof(double)];
  std::memcpy(bytes, &k, sizeof(bytes));
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return static_cast<std::size_t>(h);
}

void RoundCache::clear() {
  viewpoints_.clear();
  poses_.clear();
}

void RoundCache::mapChanged(std::span<const mapping::BlockIndex> blocks, double block_size) {
  if (blocks.empty()) return;
  const ChangedBlocks changed(blocks, block_size, std::max(reach_.viewpoint, reach_.gain));
  for (auto it = viewpoints_.begin(); it != viewpoints_.end();) {
    const bool stale = changed.near(it->second.input.position_W, reach_.viewpoint);
    it = stale ? viewpoints_.erase(it) : std::next(it);
  }
  for (auto it = poses_.begin(); it != poses_.end();) {
    const bool stale = changed.near(it->second.position_W, reach_.gain);
    it = stale ? poses_.erase(it) : std::next(it);
  }
}

ViewpointResult RoundCache::viewpoints(const PlannerMap& map, std::span<const IseInput> ises,
                                       const ViewpointConfig& config,
                                       const ParallelFor& parallel_for) {
  ++round_;
  evictIdle(viewpoints_, round_, kViewpointIdleRounds);
  stats_.viewpoint_hits = stats_.viewpoint_misses = 0;
  ViewpointResult result;
  result.status = validate(config);
  if (!result.status.ok()) return result;

  std::vector<const ViewpointEntry*> cached(ises.size(), nullptr);
  std::vector<IseInput> missing;
  std::vector<std::size_t> missing_at;
  for (std::size_t i = 0; i < ises.size(); ++i) {
    const auto it = viewpoints_.find(ises[i].voxel);
    if (it != viewpoints_.end() && sameInput(it->second.input, ises[i])) {
      it->second.last_used = round_;
      cached[i] = &it->second;
    } else {
      missing.push_back(ises[i]);
      missing_at.push_back(i);
    }
  }
  stats_.viewpoint_hits = ises.size() - missing.size();
  stats_.viewpoint_misses = missing.size();

  // Computed as generateViewpoints would, ISE by ISE (each ISE's pose depends on it alone).
  ViewpointResult fresh = generateViewpoints(map, missing, config, parallel_for);
  if (!fresh.status.ok()) return fresh;
  std::vector<std::optional<Viewpoint>> computed(missing.size());
  for (Viewpoint& v : fresh.viewpoints) {
    const std::uint32_t k = v.source_ises.front();
    v.source_ises.clear();
    computed[k] = std::move(v);
  }
  for (std::size_t k = 0; k < missing.size(); ++k) {
    ViewpointEntry& e = viewpoints_[missing[k].voxel];
    e.input = missing[k];
    e.found = computed[k];
    e.last_used = round_;
    cached[missing_at[k]] = &e;
  }
  for (std::size_t i = 0; i < ises.size(); ++i) {
    const ViewpointEntry& e = *cached[i];
    if (!e.found) {
      result.unreachable.push_back(static_cast<std::uint32_t>(i));
      continue;
    }
    Viewpoint v = *e.found;
    v.source_ises = {static_cast<std::uint32_t>(i)};
    result.alternatives_used += v.nominal ? 0 : 1;
    result.viewpoints.push_back(std::move(v));
  }
  return result;
}

std::vector<std::vector<std::uint32_t>> RoundCache::visible(const PlannerMap& map,
                                                            std::span<const IseInput> ises,
                                                            std::span<const Pose4> poses,
                                                            const GainConfig& config,
                                                            const ParallelFor& parallel_for) {
  evictIdle(poses_, round_, kPoseIdleRounds);
  std::vector<std::vector<std::uint32_t>> out(poses.size());
  stats_.gain_hits = stats_.gain_misses = 0;
  if (ises.empty() || poses.empty() || !config.camera.valid()) return out;

  // One entry per distinct pose, taken before the parallel part (which must not insert). A
  // pose repeated within the round is evaluated without the cache the second time.
  std::vector<PoseEntry*> entry(poses.size(), nullptr);
  for (std::size_t q = 0; q < poses.size(); ++q) {
    const Pose4& pose = poses[q];
    if (!isFinite(pose.position_W) || !std::isfinite(pose.yaw)) continue;
    const PoseKey key{pose.position_W.x(), pose.position_W.y(), pose.position_W.z(), pose.yaw};
    auto [it, inserted] = poses_.try_emplace(key);
    if (!inserted && it->second.last_used == round_) continue;  // repeated this round
    it->second.position_W = pose.position_W;
    it->second.last_used = round_;
    entry[q] = &it->second;
  }

  const IseIndex index(ises, std::max(1.0, 0.5 * config.camera.max_range));
  std::vector<std::size_t> hits(poses.size(), 0), misses(poses.size(), 0);
  runParallel(parallel_for, poses.size(), [&](std::size_t q) {
    const Pose4& pose = poses[q];
    if (!isFinite(pose.position_W) || !std::isfinite(pose.yaw)) return;
    PoseEntry* e = entry[q];
    const auto& known =
        e != nullptr ? e->line_of_sight : std::vector<std::pair<mapping::GlobalVoxelIndex, bool>>{};
    std::vector<std::pair<mapping::GlobalVoxelIndex, bool>> learned;
    const mapping::Index3Less less;
    std::vector<std::uint32_t>& seen = out[q];
    index.forEachWithin(pose.position_W, config.camera.max_range, [&](std::uint32_t i) {
      if (!config.camera.sees(pose, ises[i].position_W, config.fov_margin_deg)) return;
      const mapping::GlobalVoxelIndex& v = ises[i].voxel;
      const auto it =
          std::lower_bound(known.begin(), known.end(), v,
                           [&](const auto& a, const auto& b) { return less(a.first, b); });
      bool clear;
      if (it != known.end() && it->first == v) {
        clear = it->second;
        ++hits[q];
      } else {
        clear = map.isLineOfSightClear(pose.position_W, v);
        learned.emplace_back(v, clear);
        ++misses[q];
      }
      if (clear) seen.push_back(i);
    });
    std::sort(seen.begin(), seen.end());
    if (e != nullptr && !learned.empty()) {
      std::sort(learned.begin(), learned.end(),
                [&](const auto& a, const auto& b) { return less(a.first, b.first); });
      std::vector<std::pair<mapping::GlobalVoxelIndex, bool>> merged;
      merged.reserve(e->line_of_sight.size() + learned.size());
      std::merge(e->line_of_sight.begin(), e->line_of_sight.end(), learned.begin(), learned.end(),
                 std::back_inserter(merged),
                 [&](const auto& a, const auto& b) { return less(a.first, b.first); });
      e->line_of_sight = std::move(merged);
    }
  });
  for (std::size_t q = 0; q < poses.size(); ++q) {
    stats_.gain_hits += hits[q];
    stats_.gain_misses += misses[q];
  }
  return out;
}

}  // namespace gs::planner
