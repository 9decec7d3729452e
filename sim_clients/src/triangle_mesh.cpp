#include "gs/sim/triangle_mesh.h"

namespace gs::sim {

Eigen::AlignedBox3f TriangleMesh::bounds() const {
  Eigen::AlignedBox3f box;
  for (const auto& f : faces) {
    for (int k = 0; k < 3; ++k) box.extend(vertices[f[k]]);
  }
  return box;
}

double TriangleMesh::triangleArea(std::size_t f) const {
  const auto& t = faces[f];
  const Eigen::Vector3d a = vertices[t[0]].cast<double>();
  const Eigen::Vector3d b = vertices[t[1]].cast<double>();
  const Eigen::Vector3d c = vertices[t[2]].cast<double>();
  return 0.5 * (b - a).cross(c - a).norm();
}

double TriangleMesh::area() const {
  double sum = 0.0;
  for (std::size_t f = 0; f < faces.size(); ++f) sum += triangleArea(f);
  return sum;
}

Eigen::Vector3f TriangleMesh::faceNormal(std::size_t f) const {
  const auto& t = faces[f];
  const Eigen::Vector3f n =
      (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
  const float len = n.norm();
  return len > 0.f ? Eigen::Vector3f(n / len) : Eigen::Vector3f::Zero();
}

void TriangleMesh::append(const TriangleMesh& other) {
  const int offset = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  faces.reserve(faces.size() + other.faces.size());
  for (const auto& f : other.faces) faces.push_back(f + Eigen::Vector3i::Constant(offset));
}

void TriangleMesh::transform(const Eigen::Affine3f& T) {
  for (auto& v : vertices) v = T * v;
  // A mirroring transform would turn every face inside out; keep outward normals outward.
  if (T.linear().determinant() < 0.f) flip();
}

std::size_t TriangleMesh::removeDegenerate(float min_area) {
  const int n = static_cast<int>(vertices.size());
  std::size_t kept = 0;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const auto& t = faces[f];
    if ((t.array() < 0).any() || (t.array() >= n).any()) continue;
    if (triangleArea(f) <= min_area) continue;
    faces[kept++] = t;
  }
  const std::size_t dropped = faces.size() - kept;
  faces.resize(kept);
  return dropped;
}

void TriangleMesh::flip() {
  for (auto& f : faces) std::swap(f[1], f[2]);
}

}  // namespace gs::sim
