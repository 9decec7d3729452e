// Projective integration, the integrator's alternative to ray casting (TsdfIntegratorConfig::
// projective).
//
// Ray casting steps each (bundled) ray through every voxel from the sensor to the end of its
// truncation band, so a voxel near the sensor is crossed by thousands of rays in one frame, and
// every pixel must first be turned into an end-point key and bundled. Here each voxel of the
// blocks in the view frustum is instead projected once into the depth image, as Open3D and
// nvblox do, and gets the ray-cast update its pixel's return would give it, taken along the
// voxel's own ray: the distance from the voxel to the return, clipped to ±tau (dropped below
// -tau); free space (+tau) up to max range for a no-return pixel with clearing on; nothing for a
// too-near return. Its weight is what the rays crossing it would have summed: the voxel's
// falloff-weighted cross-section in pixels, (pi/3)·R²·fx·fy / (r²·cos³θ), times the paper's
// 1/r², i.e. (pi/3)·R²·fx·fy / (r·z³), with R the falloff radius, r the voxel-sensor distance
// and z its depth.
#pragma once

#include "gs/mapping/tsdf_integrator.h"
#include "gs/mapping/tsdf_layer.h"
#include "gs/mapping/types.h"

#include <cstddef>
#include <vector>

namespace gs::mapping::detail {

// A ray updates a voxel with weight falling linearly to zero at this many half-diagonals from
// the voxel centre (rays grazing silhouettes eroded surfaces otherwise).
inline constexpr double kFalloffScale = 0.6;

struct ProjectiveParams {
  double tau = 0.0;             // truncation distance [m]
  double max_z = 0.0;           // camera max range [m]
  bool clearing = true;         // no-return pixels carve to max range
  bool carving = true;          // free space in front of returns is updated
  double max_ray_length = 0.0;  // 0 = none
  int threads = 1;
  double thread_grain = 1.0;  // scales the work a stage needs per thread (0: always split)
  PixelKernel kernel = PixelKernel::kSse2;  // which build of the loops runs: projectiveKernel()
};

// The build of the pixel and voxel loops that runs for a requested kernel: kScalar and kSse2
// the SSE2 (baseline) build, kAvx2 the AVX2 one, kAvx512 and kAuto the widest the CPU has.
PixelKernel projectiveKernel(PixelKernel want);

// What the voxel pass needs of the frame's pixels beyond the depth image itself: for tiles of
// kTile² pixels, the largest depth any update reaches in each, to skip blocks. Each voxel
// classifies its own pixel (reading the depth directly), so no per-pixel buffer is written.
// Kept between frames (the integrator owns one).
struct ProjectiveImage {
  int width = 0, height = 0;
  static constexpr int kTile = 16;
  int tiles_x = 0, tiles_y = 0;
  std::vector<float> tile_reach;
  std::vector<float> x2_of_u;  // ((u - cx) / fx)², for the length cap of the pixel counts
  CameraIntrinsics k{};
  std::size_t surface_pixels = 0, clearing_pixels = 0;
};

// Fills `image` for `frame`: tile reaches (conservative: a surface pixel reaches its depth +
// tau, a clearing one max range or the length cap, whichever is nearer) and the pixel counts
// the ray stage would report.
void scanPixels(const DepthFrame& frame, const ProjectiveParams& params, ProjectiveImage* image);

// Blocks whose bounding sphere meets the frustum in front of the depth some pixel's update
// reaches, sorted by Index3Less. Conservative: a listed block may get no update.
std::vector<BlockIndex> frustumBlocks(const DepthFrame& frame, const ProjectiveImage& image,
                                      double block_size);

// Updates of block `b`'s voxels (kVoxelsPerBlock each, linear index): weight increment (0 = no
// update) and signed distance. The voxel's pixel is classified as the ray stage classifies
// pixels, along the voxel's own ray from the sensor. Without carving, voxels more than tau in
// front of a return are left alone (no-return pixels still clear). Returns whether any voxel is
// updated.
bool blockUpdates(const BlockIndex& b, const DepthFrame& frame, const ProjectiveParams& params,
                  double voxel_size, float* weights, float* distances);

}  // namespace gs::mapping::detail
