// The 3x3 smoothing of the stereo depth map, on OpenCV matrix arithmetic. Kept in its own file
// so OpenCV's headers stay out of everything else.
#include <opencv2/core.hpp>

#include "gs/sim/depth_camera.h"

namespace gs::sim {

void smoothDepth(DepthImage& image, double max_rel_jump) {
  if (image.width < 1 || image.height < 1) return;
  cv::Mat depth(image.height, image.width, CV_32F, image.depth.data());
  cv::Mat padded;
  cv::copyMakeBorder(depth, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  const cv::Mat valid_centre = depth > 0.f;  // 255 where valid
  const cv::Mat tolerance = depth * static_cast<float>(max_rel_jump);
  cv::Mat sum = cv::Mat::zeros(depth.size(), CV_32F);
  cv::Mat count = cv::Mat::zeros(depth.size(), CV_32F);
  cv::Mat diff, use, usef;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const cv::Mat nb = padded(cv::Rect(1 + dx, 1 + dy, image.width, image.height));
      cv::absdiff(nb, depth, diff);
      // A neighbour counts when it is a return and on the same surface as the centre.
      use = (nb > 0.f) & (diff <= tolerance);
      use.convertTo(usef, CV_32F, 1.0 / 255.0);
      sum += nb.mul(usef);
      count += usef;
    }
  }
  cv::Mat smoothed;
  cv::divide(sum, cv::max(count, 1.f), smoothed);
  // Holes stay holes: only pixels that had a return get a value.
  smoothed.setTo(0.f, ~valid_centre);
  smoothed.copyTo(depth);
}

}  // namespace gs::sim
