// PlannerMap: the small, read-only view of the map every planner stage works against. The
// production implementation (LayerMapView) reads a TsdfLayer snapshot and its CollisionMap;
// tests may implement PlannerMap with analytic obstacles.
#pragma once

#include "gs/mapping/collision_map.h"
#include "gs/mapping/hit_layer.h"
#include "gs/mapping/tsdf_layer.h"
#include "gs/planner/common.h"

#include <limits>

namespace gs::planner {

class PlannerMap {
 public:
  virtual ~PlannerMap() = default;

  // A UAV may be at p_W: inside the mission bounds, above the minimum altitude, and the sphere
  // of the collision radius around p_W is known free space (unknown counts as occupied).
  virtual bool isPoseFree(const Eigen::Vector3d& p_W) const = 0;

  // Near a UAV, where the map may not have seen (behind and just in front of its camera) and
  // unknown space is therefore not held against it: no surface the map HAS seen (occupied, or
  // hit evidence) lies within `radius` of p_W. Weaker than isPoseFree; the default (maps
  // without such a distinction) is true.
  virtual bool isClearOfSeenSurface(const Eigen::Vector3d& /*p_W*/, double /*radius*/) const {
    return true;
  }
  // Distance [m] from p_W to the nearest seen surface voxel centre, capped at max_m.
  virtual double seenSurfaceDistance(const Eigen::Vector3d& /*p_W*/, double max_m) const {
    return max_m;
  }
  virtual double collisionRadius() const { return 0.0; }

  // Step [m] of discrete motion checks (<= r_v/2 so no voxel can slip between two checks).
  virtual double motionResolution() const = 0;

  // True when no occupied voxel lies on the segment from from_W to the centre of `target`,
  // excluding the target voxel itself. Unknown voxels do not block (see gain.h for why).
  virtual bool isLineOfSightClear(const Eigen::Vector3d& from_W,
                                  const mapping::GlobalVoxelIndex& target) const = 0;

  virtual const Aabb& bounds() const = 0;
  virtual double voxelSize() const = 0;

  // [m] A map change farther than this from p_W cannot change isPoseFree(p_W): what lets a
  // planning round keep answers from the rounds before it (round_cache.h). The default, for
  // maps that cannot say, is infinite: every change invalidates everything.
  virtual double changeReach() const { return std::numeric_limits<double>::infinity(); }

  // The part of bounds() the map has observed anything in (its allocated blocks), clipped to
  // bounds(): outside it every pose is unknown, so a roadmap need not sample there yet. The
  // default is the whole of bounds().
  virtual Aabb observedBounds() const { return bounds(); }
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
  // `hits` (optional) adds the hit evidence to isClearOfSeenSurface.
  LayerMapView(const mapping::TsdfLayer* layer, const mapping::CollisionMap* collision,
               const Config& config, const mapping::CollisionMap* surface = nullptr,
               const mapping::HitLayer* hits = nullptr);

  bool isPoseFree(const Eigen::Vector3d& p_W) const override;
  bool isClearOfSeenSurface(const Eigen::Vector3d& p_W, double radius) const override;
  double seenSurfaceDistance(const Eigen::Vector3d& p_W, double max_m) const override;
  double collisionRadius() const override { return config_.collision_radius; }
  double motionResolution() const override { return 0.5 * layer_->voxelSize(); }
  bool isLineOfSightClear(const Eigen::Vector3d& from_W,
                          const mapping::GlobalVoxelIndex& target) const override;
  const Aabb& bounds() const override { return config_.bounds; }
  double voxelSize() const override { return layer_->voxelSize(); }
  // isSphereFree(p, r) compares the distance stored at p's voxel centre c, less |p - c|, with r:
  // it depends only on the obstacles (and unknown voxels) within r + 2|p - c| of p, so within
  // the larger clearance plus two voxels.
  double changeReach() const override;
  Aabb observedBounds() const override;

  const mapping::TsdfLayer& layer() const { return *layer_; }
  const Config& config() const { return config_; }

 private:
  const mapping::TsdfLayer* layer_;
  const mapping::CollisionMap* collision_;
  Config config_;
  const mapping::CollisionMap* surface_;
  const mapping::HitLayer* hits_;
  // Calls f(distance to a seen surface voxel centre) for those within max_m; f returns false
  // to stop.
  template <typename F>
  void forSeenSurfaceNear(const Eigen::Vector3d& p_W, double max_m, F&& f) const;
};

}  // namespace gs::planner
