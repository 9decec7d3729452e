#include "gs/experiments/path_clearance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "gs/sim/mesh_primitives.h"

namespace gs::experiments {
namespace {

using sim::makeBox;
using sim::RaycastScene;

protocol::Result<std::vector<PathSample>> parse(const std::string& text) {
  std::istringstream in(text);
  return parsePaths(in);
}

TEST(PathClearance, ParsesWhatGsdWrites) {
  const auto r = parse(
      "uav,t,x,y,z,yaw\n0,0.2000,0.0000,-12.5000,2.0000,1.5708\n"
      "1,0.2000,2.0000,-12.5000,2.0000,1.5708\n\n0,0.4000,0.1000,-12.4000,2.5000,-3.1000\n");
  ASSERT_TRUE(r.ok()) << r.error().message();
  ASSERT_EQ(r->size(), 3u);
  EXPECT_EQ((*r)[1].uav, 1);
  EXPECT_DOUBLE_EQ((*r)[2].t_s, 0.4);
  EXPECT_EQ((*r)[2].position_W, Eigen::Vector3d(0.1, -12.4, 2.5));
  const auto header_only = parse("uav,t,x,y,z,yaw\n");
  ASSERT_TRUE(header_only.ok());
  EXPECT_TRUE(header_only->empty());
}

TEST(PathClearance, RejectsMalformedRowsNamingTheLine) {
  struct Bad {
    const char* text;
    const char* field;
  };
  for (const Bad& b :
       {Bad{"", "paths.csv"}, Bad{"t,x,y,z\n", "paths.csv:1"},
        Bad{"uav,t,x,y,z,yaw\n0,0,1,2,3\n", "paths.csv:2"},
        Bad{"uav,t,x,y,z,yaw\n0,0,1,2,3,0,9\n", "paths.csv:2"},
        Bad{"uav,t,x,y,z,yaw\n0,0,1,2,3,0\n-1,0,1,2,3,0\n", "paths.csv:3"},
        Bad{"uav,t,x,y,z,yaw\n5000,0,1,2,3,0\n", "paths.csv:2"},
        Bad{"uav,t,x,y,z,yaw\n0.5,0,1,2,3,0\n", "paths.csv:2"},
        Bad{"uav,t,x,y,z,yaw\n0,0,,2,3,0,1\n", "paths.csv:2"},
        Bad{"uav,t,x,y,z,yaw\n0 0 1 2 3 0\n", "paths.csv:2"},
        Bad{"uav,t,x,y,z,yaw\n0,-1,1,2,3,0\n", "paths.csv:2"},
        Bad{"uav,t,x,y,z,yaw\n0,0,nan,2,3,0\n", "paths.csv:2"},
        Bad{"uav,t,x,y,z,yaw\n0,0,1,2,inf,0\n", "paths.csv:2"},
        Bad{"uav,t,x,y,z,yaw\n0,5,1,2,3,0\n1,1,1,2,3,0\n0,4,1,2,3,0\n", "paths.csv:4"}}) {
    const auto r = parse(b.text);
    ASSERT_FALSE(r.ok()) << b.text;
    EXPECT_EQ(r.error().field, b.field) << b.text;
  }
  // Each UAV has its own clock order: interleaved rows are fine.
  EXPECT_TRUE(parse("uav,t,x,y,z,yaw\n0,5,1,2,3,0\n1,1,1,2,3,0\n1,2,1,2,3,0\n").ok());
}

TEST(PathClearance, ClosestApproachTimeNearAndCrossingsOfTheSurface) {
  auto scene = RaycastScene::build(makeBox({0, 0, 0}, {2, 2, 2}));
  ASSERT_TRUE(scene.ok()) << scene.error().message();
  // UAV 0 flies beside the box, ending 0.5 m from it; UAV 1 flies through it, bottom to top.
  const std::vector<PathSample> samples = {
      {0, 0.0, {-1.5, 1, 1}}, {1, 0.0, {1, 1, -1}},  {0, 1.0, {-1.5, 1, 2}},   {1, 0.5, {1, 1, 3}},
      {0, 2.0, {-0.5, 1, 1}}, {1, 1.5, {1, 1, 3.5}}, {2, 0.0, {100, 100, 100}}};  // out of reach
  const PathClearance c = pathClearance(*scene, samples, 1.2);
  EXPECT_EQ(c.samples, samples.size());
  EXPECT_NEAR(c.min_clearance_m, 0.5, 1e-5);
  EXPECT_EQ(c.min_uav, 0);
  EXPECT_DOUBLE_EQ(c.min_t_s, 2.0);
  EXPECT_EQ(c.min_position_W, Eigen::Vector3d(-0.5, 1, 1));
  // UAV 1's first two samples are 1 m away (< 1.2) and stand for 0.5 s and 1 s; UAV 0's last
  // sample, 0.5 m away, has no next sample.
  EXPECT_NEAR(c.time_within_radius_s, 1.5, 1e-9);
  EXPECT_EQ(c.surface_crossings, 1u);
  // UAV 1's first leg, (1, 1, -1) at 0 s to (1, 1, 3) at 0.5 s, meets the bottom face (z = 0)
  // a quarter of the way.
  EXPECT_EQ(c.first_crossing_uav, 1);
  EXPECT_NEAR(c.first_crossing_t_s, 0.125, 1e-6);
  EXPECT_NEAR((c.first_crossing_W - Eigen::Vector3d(1, 1, 0)).norm(), 0.0, 1e-5);

  const PathClearance none = pathClearance(*scene, std::span(samples).last(1), 1.0);
  EXPECT_TRUE(std::isinf(none.min_clearance_m));
  EXPECT_EQ(none.min_uav, -1);
  EXPECT_EQ(none.surface_crossings, 0u);
  EXPECT_EQ(none.first_crossing_uav, -1);
}

// Two UAVs whose straight paths cross at the origin at t = 5 s, sampled only at their ends:
// the separation is the exact minimum between samples, not the smallest sampled distance.
TEST(PathSeparation, CrossingPathsMeetBetweenSamples) {
  const std::vector<PathSample> samples = {
      {0, 0.0, {-5, 0, 0}}, {1, 0.0, {0, -5, 0}}, {0, 10.0, {5, 0, 0}}, {1, 10.0, {0, 5, 0}}};
  const PathSeparation s = pathSeparation(samples);
  EXPECT_DOUBLE_EQ(s.min_separation_m, 0.0);
  EXPECT_EQ(s.uav_a, 0);
  EXPECT_EQ(s.uav_b, 1);
  EXPECT_DOUBLE_EQ(s.t_s, 5.0);
  EXPECT_EQ(s.position_a, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(s.position_b, Eigen::Vector3d(0, 0, 0));
}

// Parallel paths 3 m apart at the same speed, sampled every 1 s and every 2.5 s: 3 m all
// along, reported at the first time.
TEST(PathSeparation, ParallelPathsAtDifferentRates) {
  std::vector<PathSample> samples;
  for (int i = 0; i <= 10; ++i) samples.push_back({0, double(i), {double(i), 0, 2}});
  for (int i = 0; i <= 4; ++i) samples.push_back({1, 2.5 * i, {2.5 * i, 3, 2}});
  const PathSeparation s = pathSeparation(samples);
  EXPECT_DOUBLE_EQ(s.min_separation_m, 3.0);
  EXPECT_EQ(s.uav_a, 0);
  EXPECT_EQ(s.uav_b, 1);
  EXPECT_DOUBLE_EQ(s.t_s, 0.0);
  EXPECT_EQ(s.position_a, Eigen::Vector3d(0, 0, 2));
  EXPECT_EQ(s.position_b, Eigen::Vector3d(0, 3, 2));
}

// UAV 0 hovers at the origin (samples at 0, 3, 10, 20 s); UAV 1 passes 2 m from it along
// y = 2, x = t - 8, sampled at 0, 4 and 16 s, then stays at its last position. The closest
// approach, 2 m at t = 8 s, falls on neither UAV's samples.
TEST(PathSeparation, DifferentSampleTimesAndHoldingTheLastPosition) {
  const std::vector<PathSample> samples = {
      {0, 0.0, {0, 0, 0}},  {0, 3.0, {0, 0, 0}},  {0, 10.0, {0, 0, 0}}, {0, 20.0, {0, 0, 0}},
      {1, 0.0, {-8, 2, 0}}, {1, 4.0, {-4, 2, 0}}, {1, 16.0, {8, 2, 0}}};
  const PathSeparation s = pathSeparation(samples);
  EXPECT_NEAR(s.min_separation_m, 2.0, 1e-12);
  EXPECT_NEAR(s.t_s, 8.0, 1e-12);
  EXPECT_EQ(s.position_a, Eigen::Vector3d(0, 0, 0));
  EXPECT_NEAR((s.position_b - Eigen::Vector3d(0, 2, 0)).norm(), 0.0, 1e-12);

  // A UAV that starts late waits at its first position; one that ends early stays at its
  // last: UAV 2 appears at t = 30 s, 1 m from where UAV 0 hovers, after UAV 0's last sample.
  std::vector<PathSample> late = samples;
  late.push_back({2, 30.0, {1, 0, 0}});
  late.push_back({2, 40.0, {50, 0, 0}});
  const PathSeparation l = pathSeparation(late);
  EXPECT_DOUBLE_EQ(l.min_separation_m, 1.0);
  EXPECT_EQ(l.uav_a, 0);
  EXPECT_EQ(l.uav_b, 2);
  EXPECT_DOUBLE_EQ(l.t_s, 0.0);  // UAV 2 sat at (1, 0, 0) from the start
  EXPECT_EQ(l.position_b, Eigen::Vector3d(1, 0, 0));
}

TEST(PathSeparation, OneUavHasNoSeparation) {
  const std::vector<PathSample> samples = {{4, 0.0, {0, 0, 0}}, {4, 1.0, {1, 0, 0}}};
  const PathSeparation s = pathSeparation(samples);
  EXPECT_TRUE(std::isinf(s.min_separation_m));
  EXPECT_EQ(s.uav_a, -1);
  EXPECT_TRUE(std::isinf(pathSeparation({}).min_separation_m));
}

}  // namespace
}  // namespace gs::experiments
