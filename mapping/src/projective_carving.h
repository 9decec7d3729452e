// Projective free-space carving, the integrator's alternative to carving along every ray.
//
// Ray-cast carving steps each (bundled) ray through every voxel from the sensor to its band, so
// a voxel near the sensor is crossed by thousands of rays in one frame. Here each voxel of the
// blocks in the view frustum is instead projected once into the depth image: it is free space
// when it lies in front of its pixel's truncation band (or, for a no-return pixel with clearing
// on, within max range). Its weight increment is what the rays crossing it would have summed:
// the voxel's falloff-weighted cross-section in pixels, (pi/3)·R²·fx·fy/r², times 1/r², with
// R the falloff radius and r the voxel-sensor distance. The truncation band itself is still
// integrated along the rays.
#pragma once

#include "gs/mapping/tsdf_layer.h"
#include "gs/mapping/types.h"

#include <vector>

namespace gs::mapping::detail {

// A ray updates a voxel with weight falling linearly to zero at this many half-diagonals from
// the voxel centre (rays grazing silhouettes eroded surfaces otherwise).
inline constexpr double kFalloffScale = 0.6;

// Per pixel, the camera depth below which a voxel projecting there is free (0: none). Pixels
// are classified as the ray stage classifies them: a return in [min_range, max_range] frees up
// to tau in front of its end point (along the ray), a no-return pixel frees up to max range
// when clearing is on, a too-near return frees nothing. Kept between frames (the integrator
// owns one): fresh megabyte buffers per frame cost more in page faults than the pass itself.
struct FreeSpaceImage {
  int width = 0, height = 0;
  std::vector<float> limit_z;
  // Tiles of kTile² pixels: the largest limit in each, to skip blocks behind everything seen.
  static constexpr int kTile = 16;
  int tiles_x = 0, tiles_y = 0;
  std::vector<float> tile_max;
  // 1 / |(x, y, 1)| per pixel (ray length per unit depth, inverted) for `scale_k`.
  std::vector<float> inv_ray_scale;
  CameraIntrinsics scale_k{};
};

struct CarvingParams {
  double tau = 0.0;             // truncation distance [m]
  double max_z = 0.0;           // camera max range [m]
  bool clearing = true;         // no-return pixels carve to max range
  double max_ray_length = 0.0;  // 0 = none
  int threads = 1;
};

void freeSpaceLimits(const DepthFrame& frame, const CarvingParams& params, FreeSpaceImage* image);

// Blocks whose bounding sphere meets the frustum in front of some pixel's limit, sorted by
// Index3Less. Conservative: a listed block may still have no free voxel.
std::vector<BlockIndex> frustumBlocks(const DepthFrame& frame, const FreeSpaceImage& image,
                                      double block_size);

// Weight increments of block `b`'s voxels (kVoxelsPerBlock, linear index; 0 = not free in this
// frame). Returns whether any voxel is free.
bool freeSpaceWeights(const BlockIndex& b, const DepthFrame& frame, const FreeSpaceImage& image,
                      double voxel_size, float* weights);

}  // namespace gs::mapping::detail
