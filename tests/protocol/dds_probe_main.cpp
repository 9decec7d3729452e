// gs-dds-probe: one DDS participant in a process of its own, for the security tests (Cyclone
// allows one security configuration per domain and process, so the station under test and
// each intruder must be separate processes, as on a real site). It says a hello for --hello-id
// and tries to write the station's topics, native and ROS 2 (rt/uav0/plan, rt/clock), and the
// ROS 2 topics of UAVs 0 and 1 (rt/uav<k>/pose); prints what it could do as one JSON line.
//   gs-dds-probe --domain D --partition P [--security DIR --identity WHO] --hello-id N
//                [--wait-ms T]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "gs/protocol/dds.h"
#include "gs/protocol/ros2/dds.h"
#include "sample_messages.h"

using namespace gs::protocol;

int main(int argc, char** argv) {
  DdsConfig c;
  uint32_t hello_id = 0;
  int wait_ms = 5000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--domain") c.domain_id = static_cast<uint32_t>(std::stoul(value));
    if (flag == "--partition") c.partition = value;
    if (flag == "--security") c.security_dir = value;
    if (flag == "--identity") c.security_identity = value;
    if (flag == "--hello-id") hello_id = static_cast<uint32_t>(std::stoul(value));
    if (flag == "--wait-ms") wait_ms = std::stoi(value);
  }
  auto p = Participant::create(c);
  if (!p) {
    std::printf("{\"participant\":false,\"error\":\"%s\"}\n", p.error().message().c_str());
    return 2;
  }
  const auto wait = std::chrono::milliseconds(wait_ms);
  auto hello = Writer<UavHello>::create(*p);
  bool matched = false, written = false;
  if (hello) {
    matched = hello->waitForReaders(1, wait);
    UavHello h = gs::protocol::testing::sampleHello();
    h.uav_id = hello_id;
    written = !hello->write(h);
    hello->waitForAcks(wait);
  }
  auto plan = Writer<PathAssignment>::create(*p);
  auto tick = Writer<ClockTick>::create(*p);
  if (plan) {
    (void)plan->write(gs::protocol::testing::samplePath(3));
    plan->waitForAcks(std::chrono::milliseconds(500));
  }
  using ros2::Ros2Qos;
  const bool ros2_plan =
      ros2::Ros2Writer<ros2::Path>::create(*p, "uav0/plan", Ros2Qos::latched()).ok();
  const bool ros2_clock = ros2::Ros2Writer<ros2::Clock>::create(*p, "clock", Ros2Qos::clock()).ok();
  const bool ros2_pose0 =
      ros2::Ros2Writer<ros2::PoseStamped>::create(*p, "uav0/pose", Ros2Qos::sensorData()).ok();
  const bool ros2_pose1 =
      ros2::Ros2Writer<ros2::PoseStamped>::create(*p, "uav1/pose", Ros2Qos::sensorData()).ok();
  const bool ros2_tf_reader =
      ros2::Ros2Reader<ros2::TFMessage>::create(*p, "tf", Ros2Qos::tf()).ok();
  auto b = [](bool v) { return v ? "true" : "false"; };
  std::printf(
      "{\"participant\":true,\"hello_writer\":%s,\"matched\":%s,\"hello_written\":%s,"
      "\"plan_writer\":%s,\"tick_writer\":%s,\"ros2_plan_writer\":%s,"
      "\"ros2_clock_writer\":%s,\"ros2_uav0_pose_writer\":%s,\"ros2_uav1_pose_writer\":%s,"
      "\"ros2_tf_reader\":%s}\n",
      b(bool(hello)), b(matched), b(written), b(bool(plan)), b(bool(tick)), b(ros2_plan),
      b(ros2_clock), b(ros2_pose0), b(ros2_pose1), b(ros2_tf_reader));
  return 0;
}
