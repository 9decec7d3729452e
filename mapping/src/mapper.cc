#include "gs/mapping/mapper.h"

#include "gs/mapping/serialization.h"

#include <algorithm>
#include <chrono>
#include <iterator>

namespace gs::mapping {
namespace {

// Hits ignore the returns the integrator ignores.
HitLayer::Config hitConfig(const MapperConfig& c) {
  HitLayer::Config h = c.hits;
  if (!(h.max_ray_length > 0.0)) h.max_ray_length = c.integrator.max_ray_length;
  return h;
}

}  // namespace

Mapper::Mapper(const Config& config)
    : config_(config),
      layer_(config.layer),
      integrator_(&layer_, config.integrator),
      hits_(&layer_, hitConfig(config)),
      ises_(&layer_),
      mesh_(&layer_, config.mesh),
      collision_(&layer_, config.collision, config.hit_obstacles ? &hits_ : nullptr) {
  if (config.surface_collision) {
    CollisionMap::Config c = config.collision;
    c.unknown_is_obstacle = false;
    surface_collision_ =
        std::make_unique<CollisionMap>(&layer_, c, config.hit_obstacles ? &hits_ : nullptr);
  }
}

IntegrationResult Mapper::integrate(const DepthFrame& frame) {
  IntegrationResult r = integrator_.integrate(frame);
  if (!r.ok()) return r;
  const auto t0 = std::chrono::steady_clock::now();
  if (config_.update_ises) ises_.update(r.changed_blocks);
  if (config_.update_mesh) mesh_.update(r.changed_blocks);
  if (config_.update_collision) {
    std::vector<BlockIndex> changed = r.changed_blocks;
    if (config_.hit_obstacles) {
      const std::vector<BlockIndex> flipped = hits_.integrate(frame, r.changed_blocks);
      std::vector<BlockIndex> merged;
      std::set_union(changed.begin(), changed.end(), flipped.begin(), flipped.end(),
                     std::back_inserter(merged), Index3Less());
      changed = std::move(merged);
    }
    collision_.update(changed);
    if (surface_collision_) surface_collision_->update(changed);
  }
  last_derived_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

Status Mapper::save(const std::string& path) const { return saveLayer(layer_, path); }

Status Mapper::load(const std::string& path) {
  const Status s = loadLayer(path, &layer_);
  if (!s.ok()) return s;
  hits_.clear();
  config_.layer = layer_.config();
  rebuildDerived();
  return s;
}

Status Mapper::saveState(std::ostream& tsdf, std::ostream& hits) const {
  if (Status s = saveLayer(layer_, tsdf); !s.ok()) return s;
  return hits_.save(hits);
}

void Mapper::serializeState(std::vector<char>* tsdf, std::vector<char>* hits) const {
  *tsdf = serializeLayer(layer_);
  *hits = hits_.serialize();
}

Status Mapper::loadState(std::istream& tsdf, std::istream& hits) {
  TsdfLayer layer(layer_.config());
  if (Status s = loadLayer(tsdf, &layer); !s.ok()) return s;
  if (layer.voxelSize() != layer_.voxelSize()) {
    return Status::error(ErrorCode::kFormat, "checkpoint: voxel size differs from the map's");
  }
  // The hit layer reads voxel geometry from the live layer (same voxel size, checked above).
  HitLayer loaded_hits(&layer_, hits_.config());
  if (Status s = loaded_hits.load(hits); !s.ok()) return s;
  layer_ = std::move(layer);
  hits_ = std::move(loaded_hits);
  config_.layer = layer_.config();
  rebuildDerived();
  return Status::success();
}

void Mapper::rebuildDerived() {
  if (config_.update_ises) ises_.recomputeAll();
  if (config_.update_mesh) mesh_.recomputeAll();
  if (config_.update_collision) collision_.recomputeAll();
  if (config_.update_collision && surface_collision_) surface_collision_->recomputeAll();
}

}  // namespace gs::mapping
