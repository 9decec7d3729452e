// Test helper: a valid UavHello for registry and fleet tests (8×6 camera, 0.5–8 m range).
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

}  // namespace gs::server::test
