// Mapper: the facade the ground station uses. Owns the TSDF layer, the hit evidence beside it
// and everything derived from them (ISE set, mesh, collision map) and keeps them consistent
// after each integrated frame.
// Not thread-safe: call from one thread (or guard externally); take layer().clone() to hand a
// snapshot to a planner running elsewhere.
#pragma once

#include "gs/mapping/collision_map.h"
#include "gs/mapping/hit_layer.h"
#include "gs/mapping/ise.h"
#include "gs/mapping/mesh_layer.h"
#include "gs/mapping/ray_cast.h"
#include "gs/mapping/tsdf_integrator.h"
#include "gs/mapping/tsdf_layer.h"
#include "gs/mapping/types.h"

#include <memory>
#include <string>
#include <vector>

namespace gs::mapping {

struct MapperConfig {
  TsdfLayer::Config layer;
  TsdfIntegrator::Config integrator;
  MeshLayer::Config mesh;
  CollisionMap::Config collision;
  HitLayer::Config hits;
  // Collision maps take obstacles from the hit evidence too (hit_layer.h: surfaces thinner
  // than a voxel). false: from the TSDF alone, as before issue 20 (for comparisons).
  bool hit_obstacles = true;
  // Also keep the clearance to occupied voxels alone (surfaceCollision()), for navigation that
  // keeps less clearance from unknown space than from surface.
  bool surface_collision = false;
  bool update_mesh = true;
  bool update_ises = true;
  bool update_collision = true;
};

class Mapper {
 public:
  using Config = MapperConfig;

  explicit Mapper(const Config& config = Config());

  // Validates and integrates one frame, then updates the enabled derived layers from the
  // changed blocks. On error nothing changes and result.status names the problem.
  IntegrationResult integrate(const DepthFrame& frame);

  const TsdfLayer& layer() const { return layer_; }
  IseTracker& ises() { return ises_; }
  const IseTracker& ises() const { return ises_; }
  const MeshLayer& mesh() const { return mesh_; }
  const HitLayer& hits() const { return hits_; }
  const CollisionMap& collision() const { return collision_; }
  const CollisionMap* surfaceCollision() const { return surface_collision_.get(); }  // or null
  const Config& config() const { return config_; }

  Status save(const std::string& path) const;
  // Replaces the layer and rebuilds derived layers. The snapshot holds the TSDF only: the hit
  // evidence starts empty, so thin surfaces are obstacles again once frames see them.
  Status load(const std::string& path);
  // A checkpoint of everything integration changes (issue 22): the TSDF (saveLayer's format)
  // and the hit evidence (HitLayer::save). loadState replaces both, then rebuilds the derived
  // layers; loading a checkpoint and integrating the frames after it gives the same map as
  // integrating every frame. On error nothing changes.
  Status saveState(std::ostream& tsdf, std::ostream& hits) const;
  // The same bytes in memory (a checkpoint copies them under the map's lock, writes them after).
  void serializeState(std::vector<char>* tsdf, std::vector<char>* hits) const;
  Status loadState(std::istream& tsdf, std::istream& hits);

  double lastDerivedUpdateMs() const { return last_derived_ms_; }  // hits, mesh, ISE, collision

 private:
  void rebuildDerived();

  Config config_;
  TsdfLayer layer_;
  TsdfIntegrator integrator_;
  HitLayer hits_;
  IseTracker ises_;
  MeshLayer mesh_;
  CollisionMap collision_;
  std::unique_ptr<CollisionMap> surface_collision_;
  double last_derived_ms_ = 0.0;
};

}  // namespace gs::mapping
