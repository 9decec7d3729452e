// PlannerMap: the small, read-only view of the map every planner stage works against. The
// production implementation (LayerMapView) reads a TsdfLayer snapshot and its CollisionMap;
// tests may implement PlannerMap with analytic obstacles.
#pragma once

#include "gs/mapping/collision_map.h"
#include "gs/mapping/tsdf_layer.h"
#include "gs/planner/common.h"

namespace gs::planner {

class PlannerMap {
 public:
  virtual ~PlannerMap() = default;

  // A UAV may be at p_W: inside the mission bounds, above the minimum altitude, and the sphere
  // of the collision radius around p_W is known free space (unknown counts as occupied).
  virtual bool isPoseFree(const Eigen::Vector3d& p_W) const = 0;

  // Step [m] of discrete motion checks (<= r_v/2 so no voxel can slip between two checks).
  virtual double motionResolution() const = 0;

  // True when no occupied voxel lies on the segment from from_W to the centre of `target`,
  // excluding the target voxel itself. Unknown voxels do not block (see gain.h for why).
  virtual bool isLineOfSightClear(const Eigen::Vector3d& from_W,
                                  const mapping::GlobalVoxelIndex& target) const = 0;

  virtual const Aabb& bounds() const = 0;
  virtual double voxelSize() const = 0;
};

// Every point of the segment a–b, sampled at motionResolution() (both ends included), is free.
bool isSegmentFree(const PlannerMap& map, const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W);

class LayerMapView final : public PlannerMap {
 public:
  struct Config {
    double collision_radius = 1.0;  // [m] Table I
    // [m] from unknown space; < 0: collision_radius. Smaller needs the surface-only clearance
    // map (the constructor's `surface`); without it unknown keeps the collision radius.
    double unknown_clearance = -1.0;
    double min_altitude = 0.5;  // [m] poses below this z are refused
    Aabb bounds;                // mission bounds (world frame)
  };

  // No pointer is owned; all must outlive the view and must not change while a planning round
  // reads them (hand the planner a snapshot). `collision` counts unknown space as obstacle;
  // `surface` (optional) only occupied voxels.
  LayerMapView(const mapping::TsdfLayer* layer, const mapping::CollisionMap* collision,
               const Config& config, const mapping::CollisionMap* surface = nullptr);

  bool isPoseFree(const Eigen::Vector3d& p_W) const override;
  double motionResolution() const override { return 0.5 * layer_->voxelSize(); }
  bool isLineOfSightClear(const Eigen::Vector3d& from_W,
                          const mapping::GlobalVoxelIndex& target) const override;
  const Aabb& bounds() const override { return config_.bounds; }
  double voxelSize() const override { return layer_->voxelSize(); }

  const mapping::TsdfLayer& layer() const { return *layer_; }
  const Config& config() const { return config_; }

 private:
  const mapping::TsdfLayer* layer_;
  const mapping::CollisionMap* collision_;
  Config config_;
  const mapping::CollisionMap* surface_;
};

}  // namespace gs::planner
