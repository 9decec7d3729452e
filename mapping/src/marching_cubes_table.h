// Marching-cubes case table built at start-up instead of typed in: for each of the 256 sign
// configurations, the iso-contour is traced around the six cube faces and each closed loop is
// fan-triangulated. Ambiguous faces always separate the negative corners, a rule that depends
// only on the face's corners, so neighbouring cubes agree and the mesh is watertight.
//
// Corner c has offset (c & 1, (c >> 1) & 1, (c >> 2) & 1). Edge e = axis * 4 + j runs from
// corner edgeStart(e) along `axis`.
#pragma once

#include <array>
#include <vector>

namespace gs::mapping::mc {

struct Case {
  std::vector<std::array<int, 3>> triangles;  // edge ids
};

int edgeAxis(int e);
int edgeStart(int e);
const std::array<Case, 256>& table();

}  // namespace gs::mapping::mc
