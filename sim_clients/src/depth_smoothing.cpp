// The 3x3 smoothing of the stereo depth map: one pass over OpenCV row pointers, rows split
// over our own threads (OpenCV's pool would size itself to every core of the host, not to the
// cores this process may use). Kept in its own file so OpenCV's headers stay out of the rest.
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include "gs/sim/depth_camera.h"

namespace gs::sim {

void smoothDepth(DepthImage& image, double max_rel_jump, int threads) {
  const int W = image.width, H = image.height;
  if (W < 1 || H < 1) return;
  cv::Mat img(H, W, CV_32F, image.depth.data());
  const float jump = static_cast<float>(max_rel_jump);
  threads = std::clamp(threads, 1, H);
  // In place, without a copy of the whole image (a fresh 1.3 MB buffer a frame cost more in
  // page faults than the filter itself): each band keeps the unfiltered previous and current
  // rows in two row buffers, and the rows just outside each band are saved before any
  // thread writes.
  std::vector<int> band(static_cast<std::size_t>(threads) + 1);
  for (int t = 0; t <= threads; ++t) band[static_cast<std::size_t>(t)] = H * t / threads;
  // before[t] / after[t]: the unfiltered rows just above and below band t.
  std::vector<std::vector<float>> before(static_cast<std::size_t>(threads)),
      after(static_cast<std::size_t>(threads));
  for (int t = 0; t < threads; ++t) {
    const int begin = band[static_cast<std::size_t>(t)];
    const int end = band[static_cast<std::size_t>(t) + 1];
    if (begin >= end) continue;
    if (begin > 0) {
      const float* r = img.ptr<float>(begin - 1);
      before[static_cast<std::size_t>(t)].assign(r, r + W);
    }
    if (end < H) {
      const float* r = img.ptr<float>(end);
      after[static_cast<std::size_t>(t)].assign(r, r + W);
    }
  }
  auto body = [&](int t) {
    const int row_begin = band[static_cast<std::size_t>(t)];
    const int row_end = band[static_cast<std::size_t>(t) + 1];
    if (row_begin >= row_end) return;
    std::vector<float> prev_buf(static_cast<std::size_t>(W)), cur_buf(static_cast<std::size_t>(W));
    if (row_begin > 0) {
      const std::vector<float>& h = before[static_cast<std::size_t>(t)];
      std::copy(h.begin(), h.end(), prev_buf.begin());
    }
    for (int v = row_begin; v < row_end; ++v) {
      float* out = img.ptr<float>(v);
      std::copy(out, out + W, cur_buf.begin());
      const float* prev = prev_buf.data();
      const float* cur = cur_buf.data();
      const float* next = v + 1 >= H         ? cur
                          : v + 1 == row_end ? after[static_cast<std::size_t>(t)].data()
                                             : img.ptr<float>(v + 1);
      const bool has_prev = v > 0, has_next = v + 1 < H;
      for (int u = 0; u < W; ++u) {
        const float z = cur[u];
        // Holes stay holes: only pixels that had a return get a value.
        if (z <= 0.f) continue;
        const float tol = jump * z;
        float sum = 0.f;
        int n = 0;
        auto take = [&](float d) {
          // A neighbour counts when it is a return on the same surface as the centre.
          if (d > 0.f && std::abs(d - z) <= tol) {
            sum += d;
            ++n;
          }
        };
        for (int du = -1; du <= 1; ++du) {
          const int x = u + du;
          if (x < 0 || x >= W) continue;
          if (has_prev) take(prev[x]);
          take(cur[x]);
          if (has_next) take(next[x]);
        }
        out[u] = sum / static_cast<float>(n);  // n >= 1: the centre always counts
      }
      std::swap(prev_buf, cur_buf);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(body, t);
  body(0);
  for (auto& th : pool) th.join();
}

}  // namespace gs::sim
