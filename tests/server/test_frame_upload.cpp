// REST frame uploads decoded in the HTTP layer: the PNG header is checked against the camera
// before anything is decompressed, every part error names its field, and a good upload gives
// exactly the pixels that were sent.
#include "gs/server/frame_upload.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

namespace gs::server {
namespace {

protocol::CameraModel camera() {
  protocol::CameraModel c;
  c.width = 20;
  c.height = 10;
  c.fx = c.fy = 10;
  c.cx = 10;
  c.cy = 5;
  c.min_range_m = 0.3;
  c.max_range_m = 6.0;
  return c;
}

const char* kMeta = R"({"seq": 3, "stamp_ns": 30, "T_W_B": {"translation": [1, 2, 3],
    "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}}})";

std::string png(const cv::Mat& img) {
  std::vector<uint8_t> buf;
  EXPECT_TRUE(cv::imencode(".png", img, buf));
  return std::string(buf.begin(), buf.end());
}

cv::Mat ramp(int w, int h) {
  cv::Mat img(h, w, CV_16UC1);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) img.at<uint16_t>(v, u) = static_cast<uint16_t>(1000 + 10 * v + u);
  return img;
}

// Signature + an IHDR declaring w x h, 16-bit grey, and nothing else: a decoder would have to
// allocate w*h*2 bytes before finding out the data is missing.
std::string headerOnly(uint32_t w, uint32_t h) {
  std::string b("\x89PNG\r\n\x1a\n", 8);
  auto be32 = [&b](uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<char>((v >> s) & 0xff));
  };
  be32(13);
  b += "IHDR";
  be32(w);
  be32(h);
  b += std::string("\x10\x00\x00\x00\x00", 5);
  be32(0);  // CRC (not checked by the header reader)
  return b;
}

TEST(FrameUpload, PngWithTheCameraSizeDecodesToThePixelsSent) {
  const cv::Mat img = ramp(20, 10);
  FrameUpload up{4, kMeta, png(img), true};
  protocol::DepthFrame f;
  ASSERT_FALSE(decodeFrameUpload(up, camera(), &f));
  EXPECT_EQ(f.uav_id, 4u);
  EXPECT_EQ(f.seq, 3u);
  EXPECT_EQ(f.stamp_ns, 30);
  EXPECT_EQ(f.T_W_B.translation, Eigen::Vector3d(1, 2, 3));
  ASSERT_EQ(f.image.depth_mm.size(), 200u);
  EXPECT_EQ(f.image.depth_mm[0], 1000);
  EXPECT_EQ(f.image.depth_mm[10 * 20 - 1], 1000 + 90 + 19);
}

TEST(FrameUpload, HeaderIsReadBeforeDecoding) {
  const auto h = readPngHeader(png(ramp(20, 10)));
  ASSERT_TRUE(h);
  EXPECT_EQ(h->width, 20u);
  EXPECT_EQ(h->height, 10u);
  EXPECT_EQ(h->bit_depth, 16);
  EXPECT_EQ(h->colour_type, 0);
  EXPECT_FALSE(readPngHeader("GIF89a and more bytes than a header needs"));
  EXPECT_FALSE(readPngHeader(std::string("\x89PNG\r\n\x1a\n", 8)));

  // 8000 x 8000 declared in 33 bytes: refused for its size, never decoded.
  FrameUpload huge{0, kMeta, headerOnly(8000, 8000), true};
  protocol::DepthFrame f;
  const auto e = decodeFrameUpload(huge, camera(), &f);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->http_status, 400);
  EXPECT_EQ(e->field, "depth");
  EXPECT_NE(e->reason.find("8000x8000"), std::string::npos) << e->reason;

  // The right size declared, but no image data: the decoder's failure is a clear 400.
  FrameUpload truncated{0, kMeta, headerOnly(20, 10), true};
  const auto t = decodeFrameUpload(truncated, camera(), &f);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->field, "depth");
}

TEST(FrameUpload, EightBitOrColourPngIsRefused) {
  cv::Mat grey8(10, 20, CV_8UC1, cv::Scalar(7));
  cv::Mat colour16(10, 20, CV_16UC3, cv::Scalar(1000, 1000, 1000));
  protocol::DepthFrame f;
  for (const auto& img : {grey8, colour16}) {
    const auto e = decodeFrameUpload({0, kMeta, png(img), true}, camera(), &f);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->field, "depth");
    EXPECT_NE(e->reason.find("16-bit"), std::string::npos) << e->reason;
  }
}

TEST(FrameUpload, MetaAndRawErrorsNameTheField) {
  protocol::DepthFrame f;
  const std::string raw(20 * 10 * 2, '\0');
  struct Case {
    std::string meta, field;
  } cases[] = {
      {"[1, 2]", "meta"},
      {"{oops", "meta"},
      {R"({"T_W_B": {}})", "meta.seq"},
      {R"({"seq": -1})", "meta.seq"},
      {R"({"seq": 1, "stamp_ns": "x"})", "meta.stamp_ns"},
      {R"({"seq": 1})", "meta.T_W_B"},
  };
  for (const auto& c : cases) {
    const auto e = decodeFrameUpload({0, c.meta, raw, false}, camera(), &f);
    ASSERT_TRUE(e) << c.meta;
    EXPECT_EQ(e->field, c.field) << c.meta;
  }
  const auto nan_pose = decodeFrameUpload(
      {0, R"({"seq": 1, "T_W_B": {"translation": [1, "x", 3]}})", raw, false}, camera(), &f);
  ASSERT_TRUE(nan_pose);
  EXPECT_EQ(nan_pose->field.rfind("meta.T_W_B", 0), 0u) << nan_pose->field;

  const auto short_raw = decodeFrameUpload({0, kMeta, raw.substr(1), false}, camera(), &f);
  ASSERT_TRUE(short_raw);
  EXPECT_EQ(short_raw->field, "depth");
  ASSERT_FALSE(decodeFrameUpload({0, kMeta, raw, false}, camera(), &f));
  EXPECT_EQ(f.image.depth_mm.size(), 200u);
}

}  // namespace
}  // namespace gs::server
