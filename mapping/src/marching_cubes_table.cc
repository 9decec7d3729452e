#include "marching_cubes_table.h"

#include <map>

namespace gs::mapping::mc {
namespace {

int cornerOf(int x, int y, int z) { return x | (y << 1) | (z << 2); }

// Edge id of the cube edge between corners a and b (which differ in exactly one bit).
int edgeBetween(int a, int b) {
  const int diff = a ^ b;
  const int axis = diff == 1 ? 0 : (diff == 2 ? 1 : 2);
  const int start = a & b;  // the corner with the axis bit cleared
  // The other two bits of `start`, packed, select one of the four parallel edges.
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  const int j = ((start >> u) & 1) | (((start >> v) & 1) << 1);
  return axis * 4 + j;
}

std::array<Case, 256> build() {
  std::array<Case, 256> cases;
  for (int mask = 0; mask < 256; ++mask) {
    auto negative = [mask](int c) { return ((mask >> c) & 1) != 0; };
    std::map<int, int> next;  // contour segment: edge -> following edge
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side < 2; ++side) {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        // (0,0),(1,0),(1,1),(0,1) in (u, v) is counter-clockwise about +axis.
        std::array<int, 4> ring;
        const int uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        for (int i = 0; i < 4; ++i) {
          int p[3];
          p[axis] = side;
          p[u] = uv[i][0];
          p[v] = uv[i][1];
          ring[i] = cornerOf(p[0], p[1], p[2]);
        }
        if (side == 0) std::swap(ring[1], ring[3]);  // counter-clockwise seen from outside
        // Each run of negative corners is cut off by one segment, entering edge -> leaving edge.
        for (int i = 0; i < 4; ++i) {
          const int prev = ring[(i + 3) % 4], cur = ring[i];
          if (!negative(prev) && negative(cur)) {
            int j = i;
            while (negative(ring[(j + 1) % 4])) j = (j + 1) % 4;
            next[edgeBetween(prev, cur)] = edgeBetween(ring[j], ring[(j + 1) % 4]);
          }
        }
      }
    while (!next.empty()) {
      std::vector<int> loop;
      int e = next.begin()->first;
      while (next.count(e) != 0) {
        loop.push_back(e);
        const int n = next[e];
        next.erase(e);
        e = n;
      }
      for (std::size_t i = 1; i + 1 < loop.size(); ++i) {
        cases[static_cast<std::size_t>(mask)].triangles.push_back({loop[0], loop[i], loop[i + 1]});
      }
    }
  }
  return cases;
}

}  // namespace

int edgeAxis(int e) { return e / 4; }

int edgeStart(int e) {
  const int axis = e / 4, j = e % 4;
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  return ((j & 1) << u) | (((j >> 1) & 1) << v);
}

const std::array<Case, 256>& table() {
  static const std::array<Case, 256> cases = build();
  return cases;
}

}  // namespace gs::mapping::mc
