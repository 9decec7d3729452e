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
  const cv::Mat src = cv::Mat(H, W, CV_32F, image.depth.data()).clone();
  cv::Mat dst(H, W, CV_32F, image.depth.data());
  const float jump = static_cast<float>(max_rel_jump);
  auto body = [&](int row_begin, int row_end) {
    for (int v = row_begin; v < row_end; ++v) {
      const float* prev = src.ptr<float>(std::max(v - 1, 0));
      const float* cur = src.ptr<float>(v);
      const float* next = src.ptr<float>(std::min(v + 1, H - 1));
      const bool has_prev = v > 0, has_next = v + 1 < H;
      float* out = dst.ptr<float>(v);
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
    }
  };
  threads = std::clamp(threads, 1, H);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(body, H * t / threads, H * (t + 1) / threads);
  body(0, H / threads);
  for (auto& th : pool) th.join();
}

}  // namespace gs::sim
