#include "gs/sim/path_clearance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "gs/sim/mesh_primitives.h"

namespace gs::sim {
namespace {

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

  const PathClearance none = pathClearance(*scene, std::span(samples).last(1), 1.0);
  EXPECT_TRUE(std::isinf(none.min_clearance_m));
  EXPECT_EQ(none.min_uav, -1);
  EXPECT_EQ(none.surface_crossings, 0u);
}

}  // namespace
}  // namespace gs::sim
