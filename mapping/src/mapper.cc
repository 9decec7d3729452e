#include "gs/mapping/mapper.h"

#include "gs/mapping/serialization.h"

#include <chrono>

namespace gs::mapping {

Mapper::Mapper(const Config& config)
    : config_(config),
      layer_(config.layer),
      integrator_(&layer_, config.integrator),
      ises_(&layer_),
      mesh_(&layer_, config.mesh),
      collision_(&layer_, config.collision) {
  if (config.surface_collision) {
    CollisionMap::Config c = config.collision;
    c.unknown_is_obstacle = false;
    surface_collision_ = std::make_unique<CollisionMap>(&layer_, c);
  }
}

IntegrationResult Mapper::integrate(const DepthFrame& frame) {
  IntegrationResult r = integrator_.integrate(frame);
  if (!r.ok()) return r;
  const auto t0 = std::chrono::steady_clock::now();
  if (config_.update_ises) ises_.update(r.changed_blocks);
  if (config_.update_mesh) mesh_.update(r.changed_blocks);
  if (config_.update_collision) collision_.update(r.changed_blocks);
  if (config_.update_collision && surface_collision_) surface_collision_->update(r.changed_blocks);
  last_derived_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

Status Mapper::save(const std::string& path) const { return saveLayer(layer_, path); }

Status Mapper::load(const std::string& path) {
  const Status s = loadLayer(path, &layer_);
  if (!s.ok()) return s;
  config_.layer = layer_.config();
  rebuildDerived();
  return s;
}

void Mapper::rebuildDerived() {
  if (config_.update_ises) ises_.recomputeAll();
  if (config_.update_mesh) mesh_.recomputeAll();
  if (config_.update_collision) collision_.recomputeAll();
  if (config_.update_collision && surface_collision_) surface_collision_->recomputeAll();
}

}  // namespace gs::mapping
