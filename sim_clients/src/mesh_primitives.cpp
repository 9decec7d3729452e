#include "gs/sim/mesh_primitives.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gs::sim {
namespace {

using Eigen::Vector3f;
using Eigen::Vector3i;

int addVertex(TriangleMesh& m, const Vector3f& v) {
  m.vertices.push_back(v);
  return static_cast<int>(m.vertices.size()) - 1;
}

// Orthonormal pair perpendicular to `axis` (unit).
void perpendicularBasis(const Vector3f& axis, Vector3f& u, Vector3f& v) {
  const Vector3f helper = std::abs(axis.z()) < 0.9f ? Vector3f::UnitZ() : Vector3f::UnitX();
  u = axis.cross(helper).normalized();
  v = axis.cross(u);
}

// Generalised capped tube from rings of points; rings are ordered from start to end, each
// ring counter-clockwise seen from the end.
TriangleMesh ringsToMesh(const std::vector<std::vector<Vector3f>>& rings, const Vector3f& start,
                         const Vector3f& end, bool capped) {
  TriangleMesh m;
  const int seg = static_cast<int>(rings.front().size());
  std::vector<int> base(rings.size());
  for (std::size_t r = 0; r < rings.size(); ++r) {
    base[r] = static_cast<int>(m.vertices.size());
    for (const auto& p : rings[r]) addVertex(m, p);
  }
  for (std::size_t r = 0; r + 1 < rings.size(); ++r) {
    for (int s = 0; s < seg; ++s) {
      const int a = base[r] + s, b = base[r] + (s + 1) % seg;
      const int c = base[r + 1] + s, d = base[r + 1] + (s + 1) % seg;
      m.faces.emplace_back(a, b, d);
      m.faces.emplace_back(a, d, c);
    }
  }
  if (capped) {
    const int cs = addVertex(m, start), ce = addVertex(m, end);
    const int last = base.back();
    for (int s = 0; s < seg; ++s) {
      m.faces.emplace_back(cs, base[0] + (s + 1) % seg, base[0] + s);
      m.faces.emplace_back(ce, last + s, last + (s + 1) % seg);
    }
  }
  m.removeDegenerate();
  return m;
}

}  // namespace

TriangleMesh makeBox(const Vector3f& lo, const Vector3f& hi) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                            (i & 4) ? hi.z() : lo.z());
  }
  // Outward winding per face (-x, +x, -y, +y, -z, +z).
  const int quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    m.faces.emplace_back(q[0], q[1], q[2]);
    m.faces.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

TriangleMesh makeBeam(const Vector3f& a, const Vector3f& b, float hw) {
  const Vector3f axis = (b - a).normalized();
  Vector3f u, v;
  perpendicularBasis(axis, u, v);
  std::vector<std::vector<Vector3f>> rings(2);
  const float sq[4][2] = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
  for (int r = 0; r < 2; ++r) {
    const Vector3f c = r == 0 ? a : b;
    for (const auto& s : sq) rings[r].push_back(c + hw * (s[0] * u + s[1] * v));
  }
  return ringsToMesh(rings, a, b, true);
}

TriangleMesh makeFrustum(const Vector3f& base, float r0, float r1, float h, int seg, bool capped) {
  std::vector<std::vector<Vector3f>> rings(2);
  for (int s = 0; s < seg; ++s) {
    const float a = 2.f * std::numbers::pi_v<float> * s / seg;
    const Vector3f d(std::cos(a), std::sin(a), 0.f);
    rings[0].push_back(base + r0 * d);
    rings[1].push_back(base + r1 * d + Vector3f(0, 0, h));
  }
  return ringsToMesh(rings, base, base + Vector3f(0, 0, h), capped);
}

TriangleMesh makeTube(const Vector3f& a, const Vector3f& b, float radius, int seg) {
  const Vector3f axis = (b - a).normalized();
  Vector3f u, v;
  perpendicularBasis(axis, u, v);
  std::vector<std::vector<Vector3f>> rings(2);
  for (int s = 0; s < seg; ++s) {
    const float t = 2.f * std::numbers::pi_v<float> * s / seg;
    const Vector3f d = std::cos(t) * u + std::sin(t) * v;
    rings[0].push_back(a + radius * d);
    rings[1].push_back(b + radius * d);
  }
  return ringsToMesh(rings, a, b, true);
}

TriangleMesh makeEllipsoid(const Vector3f& c, const Vector3f& radii, int rings_n, int seg) {
  std::vector<std::vector<Vector3f>> rings;
  for (int r = 1; r < rings_n; ++r) {
    const float phi = std::numbers::pi_v<float> * (1.f - static_cast<float>(r) / rings_n);
    std::vector<Vector3f> ring;
    for (int s = 0; s < seg; ++s) {
      const float t = 2.f * std::numbers::pi_v<float> * s / seg;
      ring.push_back(c + Vector3f(radii.x() * std::sin(phi) * std::cos(t),
                                  radii.y() * std::sin(phi) * std::sin(t),
                                  radii.z() * std::cos(phi)));
    }
    rings.push_back(std::move(ring));
  }
  return ringsToMesh(rings, c - Vector3f(0, 0, radii.z()), c + Vector3f(0, 0, radii.z()), true);
}

TriangleMesh makeGroundPlane(const Eigen::Vector2f& lo, const Eigen::Vector2f& hi, float z, int nx,
                             int ny) {
  TriangleMesh m;
  nx = std::max(nx, 1);
  ny = std::max(ny, 1);
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      m.vertices.emplace_back(lo.x() + (hi.x() - lo.x()) * i / nx,
                              lo.y() + (hi.y() - lo.y()) * j / ny, z);
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      m.faces.emplace_back(a, b, d);
      m.faces.emplace_back(a, d, c);
    }
  }
  return m;
}

TriangleMesh makeGableRoof(const Vector3f& lo, const Eigen::Vector2f& hi, float ridge_z) {
  const float ym = 0.5f * (lo.y() + hi.y());
  std::vector<std::vector<Vector3f>> rings(2);
  for (int r = 0; r < 2; ++r) {
    const float x = r == 0 ? lo.x() : hi.x();
    rings[r] = {Vector3f(x, lo.y(), lo.z()), Vector3f(x, hi.y(), lo.z()), Vector3f(x, ym, ridge_z)};
  }
  const Vector3f cs(lo.x(), ym, (2 * lo.z() + ridge_z) / 3);
  const Vector3f ce(hi.x(), ym, (2 * lo.z() + ridge_z) / 3);
  return ringsToMesh(rings, cs, ce, true);
}

}  // namespace gs::sim
