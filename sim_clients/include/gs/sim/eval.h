#pragma once
// Evaluation of a reconstructed mesh against the ground truth (paper V-2, as CloudCompare's
// M3C2 was used there): dense area-weighted samples on the ground truth, pruned to the surface
// a UAV can see, coverage within e_max = r_v sqrt(3)/2, signed error along the normal oriented
// toward the side each sample is seen from, plus the cloud-to-mesh mean and the share of
// spurious reconstructed surface. A library function so that `mission run` can call it.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "gs/protocol/result.h"
#include "gs/protocol/scenario.h"
#include "gs/sim/raycast_scene.h"
#include "gs/sim/triangle_mesh.h"

namespace gs::sim {

struct EvalConfig {
  double voxel = 0.3;  // r_v (m): e_max = r_v sqrt(3) / 2
  // Camera positions must lie inside; default: the ground truth's box grown by max_range,
  // with z clamped to >= the ground truth's floor.
  std::optional<Eigen::AlignedBox3d> bounds;
  double min_range = 1.0, max_range = 8.0;  // camera depth range (m)
  double max_elevation_deg = 30.0;          // half vertical FOV of the horizontal camera
  double collision_radius = 1.0;            // a viewing position keeps this clearance (m)
  double sample_spacing = 0.0;              // 0: r_v / 3
  double grid_cell = 0.0;                   // free-space grid cell (m); 0: min(0.25, radius/2)
  int directions = 64;                      // viewing directions tried per sample side
  double error_bound = 0.0;                 // search distance along the normal; 0: 2 e_max
  std::uint64_t seed = 1;
  int threads = 0;            // 0 = hardware concurrency
  bool keep_samples = false;  // fill EvalResult::samples (for --cloud-out)
};

// The evaluation a scenario implies: its voxel, bounds, camera range and vertical FOV, and
// its collision radius; the rest at the defaults above.
EvalConfig evalConfigFor(const protocol::Scenario& scenario);

struct EvalSample {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  // unit, toward the side it is seen from
  bool covered = false;
  float distance = 0.f;  // unsigned distance to the reconstruction (m), if covered
  float error = 0.f;     // signed distance along the normal (m), if covered
};

struct EvalResult {
  double e_max = 0.0;               // m
  std::size_t gt_samples = 0;       // all samples on the ground truth
  std::size_t visible_samples = 0;  // kept after visibility pruning (one per visible side)
  std::size_t covered_samples = 0;
  std::size_t rec_samples = 0;       // samples on the reconstruction (inside the bounds)
  std::size_t spurious_samples = 0;  // of those, farther than e_max from the ground truth
  double coverage_pct = 0.0;
  double error_mean_cm = 0.0, error_std_cm = 0.0, rmse_cm = 0.0;  // over covered samples
  double c2m_mean_cm = 0.0;  // unsigned sample-to-reconstruction distance, covered samples
  double spurious_pct = 0.0;
  double visibility_s = 0.0, wall_time_s = 0.0;
  std::vector<EvalSample> samples;  // the visible samples, if keep_samples
};

protocol::Result<EvalResult> evaluate(const TriangleMesh& gt, const TriangleMesh& rec,
                                      const EvalConfig& config);

// The ground truth prepared once (its ray-cast scene and the visible samples, the costly
// part), so that many reconstructions — a mission's mesh snapshots — are evaluated cheaply.
// evaluate(gt, rec, config) == EvalReference::build(gt, config)->evaluate(rec).
class EvalReference {
 public:
  static protocol::Result<EvalReference> build(const TriangleMesh& gt, const EvalConfig& config);
  protocol::Result<EvalResult> evaluate(const TriangleMesh& rec) const;
  std::size_t visibleSamples() const { return samples_.size(); }
  const RaycastScene& groundTruth() const { return gt_scene_; }

 private:
  explicit EvalReference(RaycastScene gt_scene) : gt_scene_(std::move(gt_scene)) {}
  RaycastScene gt_scene_;
  EvalConfig config_;
  int threads_ = 1;
  double spacing_ = 0.1;
  Eigen::AlignedBox3f bounds_;
  std::size_t gt_samples_ = 0;
  std::vector<EvalSample> samples_;
  double visibility_s_ = 0.0;
};

// Area-weighted random samples, about one per spacing^2 of area.
struct SurfacePoint {
  Eigen::Vector3f position;
  Eigen::Vector3f normal;  // from the winding; orientation is decided by visibility
};
std::vector<SurfacePoint> sampleSurface(const TriangleMesh& mesh, double spacing,
                                        std::uint64_t seed);

std::string evalResultJson(const EvalResult& r);
std::string evalResultTable(const EvalResult& r);
// Visible samples with their signed error as a scalar (intensity; NaN where uncovered) and
// the covered flag (curvature), as PCD or PLY by extension, for CloudCompare.
protocol::Status writeEvalCloud(const EvalResult& r, const std::filesystem::path& file);

}  // namespace gs::sim
