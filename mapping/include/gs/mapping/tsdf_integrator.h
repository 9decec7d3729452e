// TsdfIntegrator: ray-cast integration of one depth frame into a TsdfLayer (voxblox-style
// "merged" integration). Pixels whose end points fall into the same voxel are bundled into one
// ray carrying their count, so far surfaces do not cost one ray per pixel. Each voxel a ray
// crosses within the truncation band gets phi = projective distance to the (mean) end point
// clipped to ±tau; with carving, voxels from the sensor to the band are updated as free space;
// with clearing, no-return pixels (0; and returns beyond max range) carve free space up to the
// camera's max range. Returns below min range mean "too near to measure" and are skipped. Each
// update adds weight count/z², z = voxel-sensor distance (paper IV-A).
//
// Threads split the work by block; each voxel receives its updates in a fixed order, so the
// result is bit-identical for any num_threads. Config::projective switches to projective
// integration (each frustum voxel projected into the image once), with the same guarantees.
#pragma once

#include "gs/mapping/tsdf_layer.h"
#include "gs/mapping/types.h"

#include <cstddef>
#include <memory>
#include <vector>

namespace gs::mapping {

// Which build of the per-pixel (and, projective, per-voxel) loops runs. All give bit-identical
// maps (tests/mapping/test_integrator_pixels.cc); kAuto takes the widest the CPU runs, the
// others exist so that tests and benchmarks can run each one. A kernel the build or the CPU
// lacks falls back to the next narrower one. Ray casting has scalar, SSE2 and AVX-512 pixel
// kernels (kAvx2 runs SSE2), and frames too far out for the vector kernels' exact conversions
// (|coordinate| >= 1e6 m) take the scalar path; projective integration has SSE2, AVX2 and
// AVX-512 builds (kScalar runs SSE2).
enum class PixelKernel { kAuto, kScalar, kSse2, kAvx2, kAvx512 };

struct IntegrationStats {
  std::size_t surface_pixels = 0;   // returns in [min_range, max_range]
  std::size_t clearing_pixels = 0;  // no-return / beyond-range pixels used for clearing
  std::size_t rays = 0;             // bundled rays actually cast
  std::size_t blocks_touched = 0;
  double milliseconds = 0.0;
  // Which kernel ran (ray casting with bundled rays, or projective); kAuto otherwise.
  PixelKernel pixel_kernel = PixelKernel::kAuto;
};

struct IntegrationResult {
  Status status;                           // on error nothing was modified
  std::vector<BlockIndex> changed_blocks;  // sorted by Index3Less
  IntegrationStats stats;
  bool ok() const { return status.ok(); }
};

struct TsdfIntegratorConfig {
  bool carving = true;      // update free space from the sensor to the band
  bool clearing = true;     // no-return pixels carve free space to max range
  bool bundle_rays = true;  // merge pixels ending in the same voxel
  // Integrate by projecting each voxel of the view frustum into the image once (as Open3D and
  // nvblox do) instead of casting rays: several times faster, the same updates per pixel, not
  // bit-identical to ray casting but as deterministic. carving, clearing and max_ray_length
  // mean what they mean for rays; bundle_rays does not apply. See
  // src/projective_integration.h.
  bool projective = false;
  double max_ray_length = 0.0;   // extra cap on ray length [m]; 0 = camera max_range
  double max_sane_depth = 50.0;  // any depth above this (or negative/Inf) refuses the frame
  int num_threads = 1;
  PixelKernel pixel_kernel = PixelKernel::kAuto;
  // Projective integration splits a stage over threads only when each thread gets enough work
  // to pay for waking it (thresholds measured on 2-vCPU VMs, see src/parallel.h). This scales
  // those thresholds: 0 splits every stage (tests of the parallel paths).
  double projective_thread_grain = 1.0;
};

class TsdfIntegrator {
 public:
  using Config = TsdfIntegratorConfig;

  // The layer is not owned and must outlive the integrator.
  TsdfIntegrator(TsdfLayer* layer, const Config& config = Config());
  ~TsdfIntegrator();
  TsdfIntegrator(TsdfIntegrator&&) noexcept;
  TsdfIntegrator& operator=(TsdfIntegrator&&) noexcept;

  const Config& config() const { return config_; }
  void setNumThreads(int n) { config_.num_threads = n < 1 ? 1 : n; }

  IntegrationResult integrate(const DepthFrame& frame);

  // Checks pose (finite, orthonormal rotation), intrinsics (positive focal lengths,
  // 0 <= min_range < max_range, finite), sizes (width*height == data size, exactly one depth
  // buffer) and depth values (finite, >= 0, <= max_sane_depth).
  static Status validate(const DepthFrame& frame, const Config& config);

 private:
  struct Scratch;
  void integrateProjective(const DepthFrame& frame, IntegrationResult* result);
  TsdfLayer* layer_;
  Config config_;
  std::unique_ptr<Scratch> scratch_;
};

}  // namespace gs::mapping
