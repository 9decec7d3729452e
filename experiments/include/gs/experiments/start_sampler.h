#pragma once
// Randomized start sets (`mission run --start-set K`): the fleet's N start poses drawn from K
// alone, by rejection sampling against the ground-truth mesh, so that the same K gives the
// same poses on any machine (std::mt19937_64 is fully specified by the standard; the uniform
// mapping is ours, not std::uniform_real_distribution, whose output is implementation-defined).
//
// A start is accepted when it is
//  - inside the bounds shrunk by the collision radius, and at least max(radius, min_altitude)
//    above the bounds' floor;
//  - clearance_factor x radius or more from every surface of the ground truth (ground too);
//  - within camera range of the structure (the mesh without its ground plane): its nearest
//    structure point no nearer than max(clearance, min_range) and no farther than
//    max_range - range_margin, and inside the vertical field of view (elevation at most
//    max_elevation_deg) of the horizontal camera, whose yaw faces it;
//  - in the outside free space: at least min_escaping of escape_rays rays of the upper
//    hemisphere leave the scene without a hit (a point inside a closed building, or inside a
//    hall whose floor the mesh lacks, sees neither sky nor horizon);
//  - min_separation_m or more from every start already drawn.
// UAVs are drawn in order, each from the candidates left after the previous one, so the
// first n poses of a set do not depend on how many more are drawn.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "gs/protocol/result.h"
#include "gs/protocol/scenario.h"
#include "gs/sim/raycast_scene.h"
#include "gs/sim/triangle_mesh.h"

namespace gs::experiments {

struct StartSetConfig {
  Eigen::AlignedBox3d bounds{Eigen::Vector3d(-10, -10, 0), Eigen::Vector3d(10, 10, 10)};
  double collision_radius = 1.0;            // m
  double min_altitude = 0.5;                // m above bounds.min.z
  double clearance_factor = 1.5;            // surface clearance, in collision radii
  double min_range = 1.6, max_range = 8.0;  // camera depth range (m)
  double range_margin = 1.0;                // m inside max_range
  double max_elevation_deg = 25.0;          // half vertical FOV minus a margin
  double min_separation_m = 3.0;            // between starts; at least 2 x radius
  int escape_rays = 128;                    // upper-hemisphere rays of the outside test
  int min_escaping = 4;                     // of those, how many must leave the scene
  int max_draws_per_uav = 20000;            // candidates tried per UAV before giving up
};

// The scenario's: bounds, radius, min_altitude, camera range, half vertical FOV - 5 degrees,
// separation max(3 m, 3 x radius).
StartSetConfig startSetConfigFor(const protocol::Scenario& scenario);

// The mesh without the faces lying flat on its lowest plane (a ground plane, and the bottoms
// of what stands on it): what a camera is meant to look at.
sim::TriangleMesh structureOf(const sim::TriangleMesh& scene);

// Why a candidate was refused (counted per reason when a set cannot be completed).
enum class StartReject { kNone, kBounds, kClearance, kRange, kElevation, kInside, kSeparation };

class StartSampler {
 public:
  static protocol::Result<StartSampler> build(const sim::TriangleMesh& scene,
                                              const StartSetConfig& config);
  StartSampler(StartSampler&&) noexcept;
  StartSampler& operator=(StartSampler&&) noexcept;
  ~StartSampler();

  // Start set `start_set` (> 0) for `n` UAVs; positions rounded to 1 mm and yaw to 0.01
  // degree before they are checked (so that the YAML written from them is exactly them).
  // Error, naming the UAV and the rejection counts, if max_draws_per_uav candidates fail.
  protocol::Result<std::vector<protocol::UavStartSpec>> draw(std::uint64_t start_set, int n) const;
  // The checks of one pose against the scene and the starts already drawn; `yaw_deg` (out)
  // is the yaw facing the nearest structure point.
  StartReject check(const Eigen::Vector3d& p, const std::vector<protocol::UavStartSpec>& others,
                    double* yaw_deg = nullptr) const;
  const StartSetConfig& config() const;

 private:
  struct Impl;
  explicit StartSampler(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The scenario YAML text with its `uavs:` list replaced by `starts` and, for a mesh scene,
// `scene.mesh` made absolute (resolved as protocol::resolveMeshPath does with `scene_dir`),
// so that the copy can be read from any folder. The rest of the file is kept (comments aside).
protocol::Result<std::string> scenarioWithStarts(const std::string& yaml_text,
                                                 const protocol::Scenario& scenario,
                                                 const std::vector<protocol::UavStartSpec>& starts,
                                                 const std::filesystem::path& scene_dir = {});

}  // namespace gs::experiments
