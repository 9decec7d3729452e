#include "gs/server/map_config.h"

#include <algorithm>

namespace gs::server {

mapping::Mapper::Config mapperConfig(const protocol::Scenario& s, int integration_threads) {
  mapping::Mapper::Config c;
  c.layer.voxel_size = s.map.voxel;
  c.layer.truncation_voxels = s.map.truncation_voxels;
  c.layer.max_weight = static_cast<float>(s.map.max_weight);
  c.layer.w_th = static_cast<float>(s.map.w_th);
  c.layer.bounds.min = s.bounds.min;
  c.layer.bounds.max = s.bounds.max;
  c.integrator.num_threads = std::max(1, integration_threads);
  c.integrator.max_ray_length = s.camera.max_range;
  c.integrator.projective = s.map.integration == "projective";
  // Clearance queries must answer for the collision radius plus a voxel diagonal.
  c.collision.max_distance = s.uav.collision_radius + 2.0 * s.map.voxel + 0.5;
  c.collision.num_threads = c.integrator.num_threads;
  c.surface_collision = s.uav.unknownClearance() < s.uav.collision_radius;
  c.hit_obstacles = s.map.hit_obstacles;
  // Depth noise must not clear a surface: 3 sigma of the stereo model (sigma = e_d z² / (f B)).
  if (s.camera.noise)
    c.hits.miss_margin_per_z2 = 3.0 * s.camera.e_d / (s.camera.fx * s.camera.baseline);
  c.mesh.min_corner_weight = static_cast<float>(s.map.w_th);
  return c;
}

}  // namespace gs::server
