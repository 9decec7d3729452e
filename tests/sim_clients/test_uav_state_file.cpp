// A UAV's state file: round trip, and every bad file refused naming the field.
#include "gs/sim/uav_state_file.h"

#include <gtest/gtest.h>

#include <fstream>

namespace gs::sim {
namespace {

namespace fs = std::filesystem;

protocol::BoundsSpec bounds() {
  protocol::BoundsSpec b;
  b.min = Eigen::Vector3d(-10, -10, 0);
  b.max = Eigen::Vector3d(10, 10, 5);
  return b;
}

fs::path tmpFile(const std::string& name) {
  return fs::temp_directory_path() / ("gs_state_" + name + "_" + std::to_string(::getpid()));
}

TEST(UavStateFile, RoundTrips) {
  const auto p = tmpFile("ok");
  SavedUavState s{3, {Eigen::Vector3d(1.5, -2, 3), 0.7}, 123.25};
  ASSERT_FALSE(saveUavState(p, s));
  auto back = loadUavState(p, 3, bounds());
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back->pose.position, s.pose.position);
  EXPECT_DOUBLE_EQ(back->pose.yaw, 0.7);
  EXPECT_DOUBLE_EQ(back->distance_flown_m, 123.25);
  EXPECT_FALSE(fs::exists(p.string() + ".tmp"));
  fs::remove(p);
}

TEST(UavStateFile, BadFilesAreRefusedNamingTheField) {
  const auto p = tmpFile("bad");
  struct Case {
    std::string text, field;
  } cases[] = {
      {"not json", "state_file"},
      {R"({"uav_id": 3, "x": 0, "y": 0, "z": 1, "yaw": 0})", "state_file.distance_flown_m"},
      {R"({"uav_id": 4, "x": 0, "y": 0, "z": 1, "yaw": 0, "distance_flown_m": 1})",
       "state_file.uav_id"},
      {R"({"uav_id": 3, "x": 50, "y": 0, "z": 1, "yaw": 0, "distance_flown_m": 1})",
       "state_file.x"},
      {R"({"uav_id": 3, "x": 0, "y": "a", "z": 1, "yaw": 0, "distance_flown_m": 1})",
       "state_file.y"},
      {R"({"uav_id": 3, "x": 0, "y": 0, "z": 1, "yaw": 0, "distance_flown_m": -1})",
       "state_file.distance_flown_m"},
  };
  for (const auto& c : cases) {
    std::ofstream(p) << c.text;
    auto r = loadUavState(p, 3, bounds());
    ASSERT_FALSE(r) << c.text;
    EXPECT_EQ(r.error().field, c.field) << c.text;
  }
  fs::remove(p);
  EXPECT_EQ(loadUavState(p, 3, bounds()).error().field, "state_file");  // missing
}

}  // namespace
}  // namespace gs::sim
