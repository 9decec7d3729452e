#pragma once
// Closed, outward-wound primitives that procedural scenes and tests are built from.

#include <Eigen/Core>

#include "gs/sim/triangle_mesh.h"

namespace gs::sim {

// Axis-aligned box, 12 triangles.
TriangleMesh makeBox(const Eigen::Vector3f& min, const Eigen::Vector3f& max);
// Box of square cross-section 2*half_width around the segment a-b (beams, struts, rails).
TriangleMesh makeBeam(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float half_width);
// Truncated cone along z from `base` up by `height`; capped ends (radius 0 ends are points).
TriangleMesh makeFrustum(const Eigen::Vector3f& base, float radius_bottom, float radius_top,
                         float height, int segments = 32, bool capped = true);
inline TriangleMesh makeCylinder(const Eigen::Vector3f& base, float radius, float height,
                                 int segments = 32, bool capped = true) {
  return makeFrustum(base, radius, radius, height, segments, capped);
}
// Cylinder of `radius` around the segment a-b (pipes), capped.
TriangleMesh makeTube(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float radius,
                      int segments = 16);
// Ellipsoid with semi-axes `radii`.
TriangleMesh makeEllipsoid(const Eigen::Vector3f& center, const Eigen::Vector3f& radii,
                           int rings = 16, int segments = 32);
// Horizontal rectangle at height z facing +z, split into nx * ny cells.
TriangleMesh makeGroundPlane(const Eigen::Vector2f& min, const Eigen::Vector2f& max, float z,
                             int nx = 1, int ny = 1);
// Triangular prism along x (a gable roof): footprint [min.x,max.x]x[min.y,max.y] at min.z,
// ridge at `ridge_z` above y's centre.
TriangleMesh makeGableRoof(const Eigen::Vector3f& min, const Eigen::Vector2f& max_xy,
                           float ridge_z);

}  // namespace gs::sim
