#pragma once
// An Embree 3 scene over a TriangleMesh: single rays, coherent ray streams (packets of 16),
// occlusion tests and closest-point queries. Read-only after build, so every query is safe to
// call from many threads at once. Embree itself stays out of this header.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>

#include "gs/protocol/result.h"
#include "gs/sim/triangle_mesh.h"

namespace gs::sim {

struct Ray {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f direction = Eigen::Vector3f::UnitX();  // need not be unit: t scales with it
  float t_near = 0.f;
  float t_far = std::numeric_limits<float>::infinity();
};

struct RayHit {
  float t = std::numeric_limits<float>::infinity();  // in units of |direction|
  std::uint32_t triangle = std::numeric_limits<std::uint32_t>::max();
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  // geometric, unit, from the winding
  bool hit() const { return t < std::numeric_limits<float>::infinity(); }
};

struct ClosestPoint {
  float distance = std::numeric_limits<float>::infinity();
  Eigen::Vector3f point = Eigen::Vector3f::Zero();
  std::uint32_t triangle = std::numeric_limits<std::uint32_t>::max();
  bool found() const { return distance < std::numeric_limits<float>::infinity(); }
};

class RaycastScene {
 public:
  // Copies the mesh into Embree buffers; errors if Embree cannot start or the mesh is empty.
  static protocol::Result<RaycastScene> build(const TriangleMesh& mesh);

  RaycastScene(RaycastScene&&) noexcept;
  RaycastScene& operator=(RaycastScene&&) noexcept;
  ~RaycastScene();

  RayHit intersect(const Ray& ray) const;
  // Rays are traced in packets of 16 in the given order: order them coherently (image tiles)
  // for speed. `hits` must be as long as `rays`.
  void intersect(std::span<const Ray> rays, std::span<RayHit> hits, bool coherent = true) const;
  // True if anything lies on the ray within [t_near, t_far].
  bool occluded(const Ray& ray) const;
  // Nearest surface point within `max_distance` of `p` (not found beyond it).
  ClosestPoint closestPoint(const Eigen::Vector3f& p,
                            float max_distance = std::numeric_limits<float>::infinity()) const;

  const TriangleMesh& mesh() const;

 private:
  struct Impl;
  explicit RaycastScene(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace gs::sim
