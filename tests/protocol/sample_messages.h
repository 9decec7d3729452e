#pragma once
// Valid, non-trivial messages shared by the protocol tests (values chosen so that a field
// swap or a lossy conversion changes them).

#include <random>

#include "gs/protocol/messages.h"

namespace gs::protocol::testing {

inline Pose samplePose(double seed) {
  Pose p;
  p.translation = Eigen::Vector3d(1.25 + seed, -3.1 * seed, 0.1 + 0.2);
  p.rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3 + seed, Eigen::Vector3d(1, 2, 3).normalized()));
  return p;
}

inline CameraModel sampleCamera() {
  CameraModel c;
  c.width = 752;
  c.height = 434;
  c.fx = 376.0;
  c.fy = 376.5;
  c.cx = 375.5;
  c.cy = 216.5;
  c.min_range_m = 1.6;
  c.max_range_m = 8.0;
  c.T_B_C = samplePose(0.7);
  return c;
}

inline UavHello sampleHello() { return UavHello{3, kProtocolVersion, sampleCamera()}; }

inline DepthImage sampleImage(uint32_t width, uint32_t height, uint32_t seed) {
  DepthImage image{width, height, std::vector<uint16_t>(size_t{width} * height)};
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> mm(0, 65535);
  for (uint16_t& d : image.depth_mm) d = static_cast<uint16_t>(mm(rng));
  return image;
}

inline DepthFrame sampleFrame(uint32_t width = 752, uint32_t height = 434, uint32_t seed = 7) {
  DepthFrame f;
  f.uav_id = 2;
  f.seq = 12345678901ull;
  f.stamp_ns = 98765432101;
  f.T_W_B = samplePose(0.2);
  f.image = sampleImage(width, height, seed);
  return f;
}

inline UavState sampleState() {
  UavState s;
  s.uav_id = 1;
  s.stamp_ns = 5'000'000'001;
  s.T_W_B = samplePose(1.1);
  s.velocity_W = Eigen::Vector3d(0.5, -0.25, 1.0 / 3.0);
  s.status = UavStatus::kCapturing;
  s.plan_id = 42;
  s.waypoint_index = 7;
  s.distance_flown_m = 123.456;
  return s;
}

inline PathAssignment samplePath(size_t n = 5) {
  PathAssignment p;
  p.uav_id = 4;
  p.plan_id = 9;
  for (size_t i = 0; i < n; ++i) {
    p.waypoints.push_back(
        {Eigen::Vector3d(0.1 * i, -2.0 - i, 2.5 + 0.01 * i), -1.5 + 0.3 * i, i % 2 == 0, 0.5 * i});
  }
  return p;
}

inline MissionState sampleMission() {
  return MissionState{MissionPhase::kRunning, 77'000'000'123, 314, 2718};
}

inline ClockTick sampleTick() {
  return ClockTick{17, 1'700'000'000, 100'000'000, 250'000'000, {{5, 3}, {7, 11}}};
}

inline StepDone sampleStepDone() {
  UavState s = sampleState();
  s.uav_id = 5;
  return StepDone{5, 17, 33, s};
}

}  // namespace gs::protocol::testing
