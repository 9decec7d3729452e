#pragma once
// An indexed triangle mesh in metres: the ground truth the simulator ray-casts and the
// evaluator samples. Plain data so that scenes, the camera and gs-eval share one type.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

namespace gs::sim {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> faces;  // indices into `vertices`, counter-clockwise if known

  bool empty() const { return faces.empty(); }
  std::size_t numTriangles() const { return faces.size(); }

  // Bounding box of the referenced vertices (empty box for an empty mesh).
  Eigen::AlignedBox3f bounds() const;
  // Sum of triangle areas (m^2).
  double area() const;
  double triangleArea(std::size_t f) const;
  // Unit normal from the winding; zero for a degenerate triangle.
  Eigen::Vector3f faceNormal(std::size_t f) const;

  void append(const TriangleMesh& other);
  void transform(const Eigen::Affine3f& T);
  // Drops faces with out-of-range indices or zero area; returns how many were dropped.
  std::size_t removeDegenerate(float min_area = 1e-12f);
  // Flips the winding of every face.
  void flip();
};

}  // namespace gs::sim
