// The builds of projective integration's pixel and voxel loops (mapping/src/
// projective_integration.cc): SSE2 (the x86-64 baseline), AVX2 and AVX-512, each asked for
// through TsdfIntegratorConfig::pixel_kernel, against each other.
//
// No tolerance: the three are one source compiled for three instruction sets with FMA
// contraction off and no reassociation, so every lane does the same float operations and the
// maps must be equal to the bit (the layer checksum covers every voxel's distance and weight).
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
  double max_ray_length;
  bool clearing, millimetres;
  int threads;
};

const Case kCases[] = {
    {"gsd-like, projective", 8.0, true, true, 1},
    {"cap 5 m, 2 threads", 5.0, true, false, 2},
    {"no cap, no clearing", 0.0, false, true, 1},
};

constexpr int kW = 187, kH = 109;

TsdfIntegrator::Config projective(const Case& c) {
  TsdfIntegrator::Config ic;
  ic.projective = true;
  ic.max_ray_length = c.max_ray_length;
  ic.clearing = c.clearing;
  ic.num_threads = c.threads;
  ic.projective_thread_grain = 0.0;  // split every stage, so the threaded paths run too
  return ic;
}

TEST(ProjectiveIntegration, EveryBuildOfTheLoopsGivesTheSameMap) {
  const CameraIntrinsics k{94, 94, kW / 2.0 + 0.3, kH / 2.0 - 0.2, 1.6, 8.0};
  bool avx2_ran = false, avx512_ran = false;
  for (const Case& c : kCases) {
    const Frames frames = makeFrames(kW, kH, k, c.millimetres, 6, 13);
    const Outcome sse2 = integrateAll(frames, projective(c), PixelKernel::kSse2);
    ASSERT_EQ(sse2.ran, PixelKernel::kSse2) << c.name;
    EXPECT_GT(sse2.blocks, 0u) << c.name;
    for (PixelKernel wide : {PixelKernel::kAvx2, PixelKernel::kAvx512, PixelKernel::kAuto}) {
      const Outcome o = integrateAll(frames, projective(c), wide);
      avx2_ran |= o.ran == PixelKernel::kAvx2;
      avx512_ran |= o.ran == PixelKernel::kAvx512;
      expectSame(sse2, o, c.name);
    }
  }
  if (!avx2_ran || !avx512_ran)
    GTEST_SKIP() << "this CPU lacks AVX2 or AVX-512: only the builds it runs were compared";
}

// The scalar request has no scalar projective build: it must run the SSE2 one, not fail.
TEST(ProjectiveIntegration, ScalarRequestRunsTheBaselineBuild) {
  const CameraIntrinsics k{94, 94, kW / 2.0, kH / 2.0, 1.6, 8.0};
  const Frames frames = makeFrames(kW, kH, k, true, 2, 17);
  const Outcome o = integrateAll(frames, projective(kCases[0]), PixelKernel::kScalar);
  EXPECT_EQ(o.ran, PixelKernel::kSse2);
  expectSame(o, integrateAll(frames, projective(kCases[0]), PixelKernel::kSse2), "scalar");
}

}  // namespace
}  // namespace gs::mapping
