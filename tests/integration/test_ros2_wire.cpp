// gsd --ros2 with real processes: a mission flown by uav-sim --ros2 over the ROS 2 wire only,
// watched by a plain DDS reader using ROS 2's types (as `ros2 topic echo` would be); and a
// hand-made ROS 2 UAV whose bad inputs are refused, naming the UAV and the field.
#include <gtest/gtest.h>

#include <functional>

#include "gs/protocol/ros2/convert.h"
#include "gs/protocol/ros2/dds.h"
#include "gs/protocol/scenario.h"
#include "gsd_fixture.h"

namespace gs::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
namespace ros2 = protocol::ros2;
using namespace std::chrono_literals;

std::shared_ptr<protocol::Participant> rosParticipant(uint32_t domain) {
  protocol::DdsConfig c;
  c.domain_id = domain;  // no partition: ROS 2 has none
  auto p = protocol::Participant::create(c);
  EXPECT_TRUE(p.ok()) << p.error().message();
  return p.ok() ? *p : nullptr;
}

TEST(Ros2Wire, MissionOverRos2CompletesAndPlainDdsReadersSeeItsTopics) {
  const auto dir = tempDir("ros2_mission");
  const auto scenario = (sourceDir() / "sim_clients/scenarios/box_small.yaml").string();
  Gsd gsd(dir, scenario, 2, {"--ros2", "--free-running"});
  ASSERT_TRUE(gsd.ok()) << gsd.process.log();
  auto tool = rosParticipant(gsd.domain());
  ASSERT_TRUE(tool);
  auto plans = ros2::Ros2Reader<ros2::Path>::create(tool, "uav0/plan", ros2::Ros2Qos::latched());
  auto tf = ros2::Ros2Reader<ros2::TFMessage>::create(tool, "tf", ros2::Ros2Qos::tf());
  auto state =
      ros2::Ros2Reader<ros2::String>::create(tool, "gs/mission_state", ros2::Ros2Qos::latched());
  auto ises = ros2::Ros2Reader<ros2::Marker>::create(tool, "gs/ises", ros2::Ros2Qos::latched());
  auto mesh =
      ros2::Ros2Reader<ros2::MarkerArray>::create(tool, "gs/mesh", ros2::Ros2Qos{true, true, 64});
  ASSERT_TRUE(plans.ok() && tf.ok() && state.ok() && ises.ok() && mesh.ok());

  Process uav0, uav1;
  for (auto [p, id] : {std::pair{&uav0, 0}, std::pair{&uav1, 1}}) {
    // No --partition: a ROS 2 UAV knows only the domain.
    ASSERT_TRUE(p->start({(binDir() / "uav-sim").string(), "--id", std::to_string(id), "--scenario",
                          scenario, "--domain", std::to_string(gsd.domain()), "--ros2"},
                         dir / ("uav" + std::to_string(id) + ".log")));
  }
  std::vector<ros2::Path> got_plans;
  bool tf_uav0 = false, ises_seen = false;
  size_t mesh_triangles = 0;
  std::string last_state;
  const auto deadline = std::chrono::steady_clock::now() + 240s;
  auto drain = [&] {
    for (auto& p : plans->take().messages) got_plans.push_back(std::move(p));
    for (const auto& m : tf->take().messages) {
      for (const auto& t : m.transforms) {
        tf_uav0 = tf_uav0 || (t.header.frame_id == "map" && t.child_frame_id == "uav0/base_link");
      }
    }
    for (const auto& m : state->take().messages) last_state = m.data;
    for (const auto& m : ises->take().messages) ises_seen = ises_seen || m.type == 8;
    for (const auto& a : mesh->take().messages) {
      for (const auto& m : a.markers) {
        if (m.type == ros2::Marker::kTriangleList) mesh_triangles += m.points.size() / 3;
      }
    }
  };
  while (gsd.process.running() && std::chrono::steady_clock::now() < deadline) {
    drain();
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(gsd.process.wait(std::chrono::seconds(30)), 0) << gsd.process.log();
  std::this_thread::sleep_for(300ms);
  drain();
  EXPECT_EQ(uav0.wait(std::chrono::seconds(30)), 0) << uav0.log();
  EXPECT_EQ(uav1.wait(std::chrono::seconds(30)), 0) << uav1.log();

  // Plans on rt/uav0/plan: in map, strictly increasing stamps, positions inside the bounds.
  ASSERT_FALSE(got_plans.empty()) << "no nav_msgs/Path on rt/uav0/plan";
  int64_t last_stamp = -1;
  size_t captures = 0;
  for (const auto& p : got_plans) {
    EXPECT_EQ(p.header.frame_id, "map");
    const int64_t stamp = ros2::fromRosTime(p.header.stamp);
    EXPECT_GT(stamp, last_stamp);
    last_stamp = stamp;
    for (const auto& w : p.poses) {
      captures += w.header.frame_id == "map:capture";
      EXPECT_LT(std::abs(w.pose.position.x), 20.0);
    }
  }
  EXPECT_GT(captures, 0u) << "no capture waypoint in any plan";
  EXPECT_TRUE(tf_uav0) << "no map -> uav0/base_link on rt/tf";
  EXPECT_TRUE(ises_seen) << "no ISE marker on rt/gs/ises";
  EXPECT_GT(mesh_triangles, 100u) << "no mesh on rt/gs/mesh";
  const json s = json::parse(last_state, nullptr, false);
  ASSERT_TRUE(s.is_object()) << last_state;
  EXPECT_EQ(s["state"], "complete");

  const json m = json::parse(readFile(dir / "out" / "metrics.json"), nullptr, false);
  ASSERT_FALSE(m.is_discarded());
  EXPECT_EQ(m["state"], "complete");
  EXPECT_GT(m["frames"].get<int>(), 20);
  EXPECT_EQ(m["frames_rejected"], 0);
  fs::remove_all(dir);
}

TEST(Ros2Wire, BadRos2InputsAreRefusedNamingTheUavAndFieldAndChangeNothing) {
  const auto dir = tempDir("ros2_bad");
  const auto scenario = (sourceDir() / "sim_clients/scenarios/box_small.yaml").string();
  // This UAV sends no frame the station could integrate, so the mission ends as soon as it
  // registers: --linger keeps REST up for the checks.
  Gsd gsd(dir, scenario, 1, {"--ros2", "--free-running", "--linger", "60"});
  ASSERT_TRUE(gsd.ok()) << gsd.process.log();
  auto uav = rosParticipant(gsd.domain());
  ASSERT_TRUE(uav);
  const ros2::Ros2Qos sensor{true, false, 5};
  auto info_w =
      ros2::Ros2Writer<ros2::CameraInfo>::create(uav, "uav0/camera/depth/camera_info", sensor);
  auto image_w =
      ros2::Ros2Writer<ros2::Image>::create(uav, "uav0/camera/depth/image_rect_raw", sensor);
  auto pose_w = ros2::Ros2Writer<ros2::PoseStamped>::create(uav, "uav0/pose", sensor);
  auto status_w =
      ros2::Ros2Writer<ros2::String>::create(uav, "uav0/status", ros2::Ros2Qos::reliableDefault());
  ASSERT_TRUE(info_w.ok() && image_w.ok() && pose_w.ok() && status_w.ok());
  ASSERT_TRUE(info_w->waitForReaders(1, 10s));
  ASSERT_TRUE(status_w->waitForReaders(1, 10s));
  ASSERT_TRUE(image_w->waitForReaders(1, 10s));

  // Sends until gsd's log shows `needle` (10 s at most): sensor topics are best effort, and a
  // sample written right after discovery may be lost (seen under TSan).
  auto sendUntilLogged = [&](const std::function<void()>& send, const std::string& needle) {
    for (int i = 0; i < 100; ++i) {
      send();
      for (int k = 0; k < 4; ++k) {
        if (gsd.process.log().find(needle) != std::string::npos) return true;
        std::this_thread::sleep_for(25ms);
      }
    }
    return false;
  };
  // A distorted camera: refused, nothing registered.
  protocol::CameraModel camera = protocol::scenarioCamera(*protocol::loadScenario(scenario));
  ros2::CameraInfo info = ros2::toRosCameraInfo(0, camera, 0);
  info.d[0] = 0.2;
  EXPECT_TRUE(
      sendUntilLogged([&] { info_w->write(info); }, "ROS 2 UAV 0 camera_info sample refused: d[0]"))
      << gsd.process.log();
  EXPECT_EQ(gsd.get("/api/v1/status")["uavs_registered"], 0);

  // A good camera registers it (after the 1 s between attempts).
  EXPECT_TRUE(sendUntilLogged([&] { info_w->write(ros2::toRosCameraInfo(0, camera, 0)); },
                              "ROS 2 UAV 0 registered"))
      << gsd.process.log();

  // Bad status JSON: refused, the field named.
  EXPECT_TRUE(sendUntilLogged([&] { status_w->write(ros2::String{R"({"state":"landing"})"}); },
                              "ROS 2 UAV 0 status sample refused: status.state"))
      << gsd.process.log();

  // A pose in the wrong frame: refused.
  ros2::PoseStamped pose = ros2::toRosPose(protocol::Pose{}, 1000);
  pose.header.frame_id = "odom";
  EXPECT_TRUE(sendUntilLogged([&] { pose_w->write(pose); },
                              "ROS 2 UAV 0 pose sample refused: header.frame_id"))
      << gsd.process.log();

  // An RGB image with a valid pose: refused as a frame, counted, naming the field.
  pose.header.frame_id = "map";
  pose.pose.position = {0, -5.5, 1.5};
  protocol::DepthImage d;
  d.width = camera.width;
  d.height = camera.height;
  d.depth_mm.assign(size_t{d.width} * d.height, 2000);
  ros2::Image image = ros2::toRosDepth(0, d, 1000);
  image.encoding = "rgb8";
  EXPECT_TRUE(sendUntilLogged(
      [&] {
        pose_w->write(pose);
        image_w->write(image);
      },
      "DepthFrame sample refused: encoding: from ROS 2 UAV 0"))
      << gsd.process.log();
  const json status = gsd.get("/api/v1/status");
  EXPECT_EQ(status["frames_integrated"], 0);
  EXPECT_GE(status["frames_rejected"].get<int>(), 1);  // each refused image counts
  fs::remove_all(dir);
}

// A ROS 2 UAV that gives its pose only as tf (map -> uav0/base_link on rt/tf): its images are
// paired with those poses and integrated; the same tf from another participant is refused.
TEST(Ros2Wire, PoseFromTfIsUsedOnlyFromTheUavsOwnParticipant) {
  const auto dir = tempDir("ros2_tf");
  const auto scenario = (sourceDir() / "sim_clients/scenarios/box_small.yaml").string();
  Gsd gsd(dir, scenario, 1, {"--ros2", "--free-running", "--linger", "60"});
  ASSERT_TRUE(gsd.ok()) << gsd.process.log();
  auto uav = rosParticipant(gsd.domain());
  auto intruder = rosParticipant(gsd.domain());
  ASSERT_TRUE(uav && intruder);
  const ros2::Ros2Qos sensor{true, false, 5};
  auto info_w =
      ros2::Ros2Writer<ros2::CameraInfo>::create(uav, "uav0/camera/depth/camera_info", sensor);
  auto image_w =
      ros2::Ros2Writer<ros2::Image>::create(uav, "uav0/camera/depth/image_rect_raw", sensor);
  auto tf_w = ros2::Ros2Writer<ros2::TFMessage>::create(uav, "tf", ros2::Ros2Qos::tf());
  auto forged_w = ros2::Ros2Writer<ros2::TFMessage>::create(intruder, "tf", ros2::Ros2Qos::tf());
  ASSERT_TRUE(info_w.ok() && image_w.ok() && tf_w.ok() && forged_w.ok());
  ASSERT_TRUE(image_w->waitForReaders(1, 10s));
  ASSERT_TRUE(tf_w->waitForReaders(1, 10s));
  const protocol::CameraModel camera = protocol::scenarioCamera(*protocol::loadScenario(scenario));
  protocol::Pose T_W_B;
  T_W_B.translation = {-5.5, -5.5, 1.5};
  T_W_B.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.785, Eigen::Vector3d::UnitZ()));
  protocol::DepthImage d;
  d.width = camera.width;
  d.height = camera.height;
  d.depth_mm.assign(size_t{d.width} * d.height, 3000);
  json status;
  for (int i = 0; i < 100; ++i) {
    const int64_t stamp = 1'000'000'000 + i * 100'000'000;
    info_w->write(ros2::toRosCameraInfo(0, camera, stamp));
    tf_w->write(ros2::TFMessage{{ros2::toRosTransform(0, T_W_B, stamp)}});
    image_w->write(ros2::toRosDepth(0, d, stamp));
    std::this_thread::sleep_for(100ms);
    status = gsd.get("/api/v1/status");
    if (status.is_object() && status["frames_received"].get<int>() >= 1) break;
  }
  ASSERT_TRUE(status.is_object());
  EXPECT_GE(status["frames_received"].get<int>(), 1) << gsd.process.log();
  EXPECT_EQ(status["frames_rejected"], 0) << gsd.process.log();

  protocol::Pose elsewhere = T_W_B;
  elsewhere.translation.x() = 5.0;
  bool refused = false;
  for (int i = 0; i < 100 && !refused; ++i) {
    forged_w->write(ros2::TFMessage{{ros2::toRosTransform(0, elsewhere, 5'000'000'000)}});
    std::this_thread::sleep_for(50ms);
    refused =
        gsd.process.log().find("ROS 2 UAV 0 pose sample refused: sender") != std::string::npos;
  }
  EXPECT_TRUE(refused) << gsd.process.log();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gs::testing
