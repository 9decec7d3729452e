// Test helpers: a valid UavHello for registry and fleet tests (8×6 camera, 0.5–8 m range) and
// a valid frame for it.
#pragma once

#include <cstdint>

#include "gs/protocol/messages.h"

namespace gs::server::test {

inline protocol::UavHello hello(uint32_t id) {
  protocol::UavHello h;
  h.uav_id = id;
  h.camera.width = 8;
  h.camera.height = 6;
  h.camera.fx = h.camera.fy = 4;
  h.camera.cx = 3.5;
  h.camera.cy = 2.5;
  h.camera.min_range_m = 0.5;
  h.camera.max_range_m = 8;
  return h;
}

// A valid frame for hello(id)'s camera (8×6, every pixel 1 m).
inline protocol::DepthFrame frame(uint32_t id, uint64_t seq) {
  protocol::DepthFrame f;
  f.uav_id = id;
  f.seq = seq;
  f.image.width = 8;
  f.image.height = 6;
  f.image.depth_mm.assign(48, 1000);
  return f;
}

}  // namespace gs::server::test
