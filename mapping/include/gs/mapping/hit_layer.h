// HitLayer: per-voxel evidence that a depth return ended there, kept beside the TSDF so that
// collision checks see every surface the camera returned from, however thin.
//
// Why: the TSDF's sign is an average. A plate or post thinner than a voxel, seen from both
// sides, averages to positive distances and its voxels read "empty"; a planner that takes its
// obstacles from the TSDF alone then flies through it (issue 20: a 0.2 m post on the power plant
// was crossed at 0.3 m voxels). Hits do not average away.
//
// Evidence is counted in frames, not pixels, so that a large surface and a thin one weigh the
// same per view: per frame a voxel gets one hit vote when any return ends in it, otherwise one
// miss vote when the frame saw through all of it (its centre and its eight corners project onto
// pixels whose returns lie at least miss_margin behind them, or onto no-return pixels while in
// range: a surface in a corner of the voxel is seen by a corner's pixel). A voxel
// is an obstacle while hits > 0 and misses < clear_ratio · hits: a real surface is hit by nearly
// every frame that sees it, while a stray return (stereo noise, a smoothed depth edge) is hit
// once and then seen through by the frames after it.
//
// Counts are integers updated in a fixed order, so the layer is bit-identical for any thread
// count of the integrator. Blocks exist only where some return ended.
#pragma once

#include "gs/mapping/tsdf_layer.h"
#include "gs/mapping/types.h"

#include <array>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <span>
#include <unordered_map>
#include <vector>

namespace gs::mapping {

struct HitVoxel {
  std::uint16_t hits = 0;            // frames with a return ending in this voxel (saturating)
  std::uint16_t misses = 0;          // frames that saw through it (saturating)
  std::uint32_t last_hit_frame = 0;  // frame number of the last hit vote (0 = none)
};

struct HitBlock {
  std::array<HitVoxel, kVoxelsPerBlock> voxels{};
};

struct HitLayerConfig {
  // A frame votes "seen through" when the returns at the pixels of the voxel's centre and
  // corners lie at least miss_margin_voxels · r_v + miss_margin_per_z2 · z² behind them (z:
  // their depth). The corners already keep a surface inside the voxel; the margin is for depth
  // noise: gsd sets the second term to 3 sigma of the stereo model (3 e_d / (f B)).
  double miss_margin_voxels = 1.0;
  double miss_margin_per_z2 = 0.0;  // [1/m]
  // Obstacle while misses < clear_ratio · hits. Larger keeps more stray returns; smaller risks
  // clearing a surface that some views miss. Measured in tests/mapping/test_hit_layer.cc.
  double clear_ratio = 4.0;
  // Returns whose ray is longer than this are ignored, as the integrator ignores them
  // (TsdfIntegratorConfig::max_ray_length; 0 = the camera's max range only).
  double max_ray_length = 0.0;
};

class HitLayer {
 public:
  using Config = HitLayerConfig;

  // Voxel geometry comes from `layer` (not owned, must outlive this); its blocks are not read.
  explicit HitLayer(const TsdfLayer* layer, const Config& config = Config());

  const Config& config() const { return config_; }

  // Counts one frame (validated by the caller, e.g. TsdfIntegrator::integrate). Miss votes
  // are cast only in `seen_blocks` (the blocks the TSDF integration of this frame changed:
  // the space the frame observed). Returns the blocks in which any voxel's obstacle state
  // changed, sorted by Index3Less.
  std::vector<BlockIndex> integrate(const DepthFrame& frame,
                                    std::span<const BlockIndex> seen_blocks);

  bool isObstacle(const HitVoxel& v) const {
    return v.hits > 0 && static_cast<double>(v.misses) < config_.clear_ratio * v.hits;
  }
  bool isObstacle(const GlobalVoxelIndex& v) const;
  const HitBlock* block(const BlockIndex& b) const;

  std::size_t numBlocks() const { return blocks_.size(); }
  std::size_t numObstacleVoxels() const;
  std::vector<BlockIndex> blockIndices() const;  // sorted by Index3Less
  void clear();
  std::uint64_t framesIntegrated() const { return frame_; }

  // Checkpoints (issue 22): "GSHITS\0\0", u32 version, f64 voxel size (must match the TSDF's
  // on load), u32 frame counter, u64 block count, per block (sorted) 3×i32 index + 512×(u16
  // hits, u16 misses, u32 last hit frame), then the u64 FNV-1a of every byte before it. On a
  // load error nothing changes.
  Status save(std::ostream& out) const;
  std::vector<char> serialize() const;  // the bytes save() writes
  Status load(std::istream& in);

 private:
  HitBlock& allocate(const BlockIndex& b);

  const TsdfLayer* layer_;
  Config config_;
  std::uint32_t frame_ = 0;
  std::unordered_map<BlockIndex, std::unique_ptr<HitBlock>, Index3Hash> blocks_;
};

}  // namespace gs::mapping
