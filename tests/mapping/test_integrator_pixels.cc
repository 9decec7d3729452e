// The pixel kernels of ray-cast integration (mapping/src/integrator_pixels.h): the SSE2 kernel
// and the widest one this CPU runs (AVX-512 where it has it) against the scalar path.
//
// No tolerance: each kernel does the scalar path's floating-point operations in the same order
// per lane (no FMA contraction, no reassociation; the integer conversions are exact in the
// range pickKernel admits), so the bundled rays, and therefore every voxel, must be equal to
// the bit. The layer checksum covers every voxel's distance and weight bits.
#include "kernel_frames.h"

#include <gtest/gtest.h>

namespace gs::mapping {
namespace {

using testing::expectSame;
using testing::Frames;
using testing::integrateAll;
using testing::makeFrames;
using testing::Outcome;

struct Case {
  const char* name;
  double max_ray_length;  // 0: none
  bool clearing;
  bool millimetres;
  int threads;
};

// gsd's configuration first (map_config.cpp: max_ray_length = camera range, clearing on,
// millimetre depth), then a cap well inside the range, no cap, clearing off, float depth.
const Case kCases[] = {
    {"gsd S1", 8.0, true, true, 1},   {"gsd S1, 2 threads", 8.0, true, true, 2},
    {"cap 5 m", 5.0, true, false, 1}, {"cap 5 m, no clearing", 5.0, false, true, 1},
    {"no cap", 0.0, true, false, 2},  {"no cap, no clearing", 0.0, false, false, 1},
};

// An odd width, so that the last vector group is partial in every row.
constexpr int kW = 187, kH = 109;

TEST(IntegratorPixels, Sse2KernelMatchesScalarBitForBit) {
  const CameraIntrinsics k{94, 94, kW / 2.0 + 0.3, kH / 2.0 - 0.2, 1.6, 8.0};
  for (const Case& c : kCases) {
    const Frames frames = makeFrames(kW, kH, k, c.millimetres, 6, 7);
    TsdfIntegrator::Config ic;
    ic.max_ray_length = c.max_ray_length;
    ic.clearing = c.clearing;
    ic.num_threads = c.threads;
    const Outcome scalar = integrateAll(frames, ic, PixelKernel::kScalar);
    const Outcome sse2 = integrateAll(frames, ic, PixelKernel::kSse2);
    ASSERT_EQ(scalar.ran, PixelKernel::kScalar) << c.name;
#if defined(__SSE2__)
    ASSERT_EQ(sse2.ran, PixelKernel::kSse2) << c.name << ": the SSE2 kernel did not run";
#endif
    EXPECT_GT(scalar.blocks, 0u) << c.name;
    expectSame(scalar, sse2, c.name);
  }
}

TEST(IntegratorPixels, WidestKernelOfThisCpuMatchesScalarBitForBit) {
  const CameraIntrinsics k{94, 94, kW / 2.0 + 0.3, kH / 2.0 - 0.2, 1.6, 8.0};
  bool wider_ran = false;
  for (const Case& c : kCases) {
    const Frames frames = makeFrames(kW, kH, k, c.millimetres, 6, 11);
    TsdfIntegrator::Config ic;
    ic.max_ray_length = c.max_ray_length;
    ic.clearing = c.clearing;
    ic.num_threads = c.threads;
    const Outcome scalar = integrateAll(frames, ic, PixelKernel::kScalar);
    const Outcome widest = integrateAll(frames, ic, PixelKernel::kAvx512);
    wider_ran = widest.ran == PixelKernel::kAvx512;
    expectSame(scalar, widest, c.name);
    // kAuto must take the same kernel as asking for the widest.
    EXPECT_EQ(integrateAll(frames, ic, PixelKernel::kAuto).ran, widest.ran) << c.name;
  }
  if (!wider_ran) GTEST_SKIP() << "no AVX-512 F/DQ on this CPU: only the SSE2 kernel was compared";
}

// The cap must really cut rays, or the cases above would not test the length scale: with the
// cap at the camera range, the image corners (longer rays than z) turn into clearing rays.
TEST(IntegratorPixels, CapAtCameraRangeTurnsLongCornerRaysIntoClearing) {
  const CameraIntrinsics k{94, 94, kW / 2.0, kH / 2.0, 1.6, 8.0};
  const Frames frames = makeFrames(kW, kH, k, true, 4, 3);
  TsdfIntegrator::Config capped, uncapped;
  capped.max_ray_length = 8.0;
  for (PixelKernel kernel : {PixelKernel::kScalar, PixelKernel::kAuto}) {
    const Outcome a = integrateAll(frames, capped, kernel);
    const Outcome b = integrateAll(frames, uncapped, kernel);
    EXPECT_GT(a.clearing, b.clearing);
    EXPECT_LT(a.surface, b.surface);
    EXPECT_EQ(a.surface + a.clearing, b.surface + b.clearing);
    EXPECT_NE(a.checksum, b.checksum);
  }
}

// Far from the origin the vector kernels' exact conversions no longer hold: the scalar path runs.
TEST(IntegratorPixels, FramesBeyondTheVectorRangeTakeTheScalarPath) {
  const CameraIntrinsics k{94, 94, kW / 2.0, kH / 2.0, 1.6, 8.0};
  Frames frames = makeFrames(kW, kH, k, false, 1, 5);
  frames.frames[0].T_W_C.translation() += Eigen::Vector3d(1.0e6, 0, 0);
  TsdfIntegrator::Config ic;
  ic.max_sane_depth = 50.0;
  EXPECT_EQ(integrateAll(frames, ic, PixelKernel::kSse2).ran, PixelKernel::kScalar);
}

}  // namespace
}  // namespace gs::mapping
