// One negative test per validation rule; each asserts the error names the field.

#include "gs/protocol/validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "sample_messages.h"

namespace gs::protocol {
namespace {

using namespace gs::protocol::testing;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <typename Msg>
void expectField(const Msg& m, const std::string& field, const ValidationLimits& limits = {}) {
  Status e = validate(m, limits);
  ASSERT_TRUE(e.has_value()) << "expected an error naming " << field;
  EXPECT_EQ(e->field, field) << e->message();
  EXPECT_FALSE(e->reason.empty());
}

TEST(Validation, SamplesAreValid) {
  EXPECT_FALSE(validate(sampleHello()));
  EXPECT_FALSE(validate(sampleFrame()));
  EXPECT_FALSE(validate(sampleState()));
  EXPECT_FALSE(validate(samplePath()));
  EXPECT_FALSE(validate(sampleMission()));
  EXPECT_FALSE(validate(sampleTick()));
  EXPECT_FALSE(validate(sampleStepDone()));
}

TEST(Validation, ImageAtMost4096) {
  DepthFrame f = sampleFrame(4097, 1);
  expectField(f, "image.width");
  f = sampleFrame(1, 4097);
  expectField(f, "image.height");
  EXPECT_FALSE(validate(sampleFrame(4096, 2)));
  EXPECT_FALSE(validate(sampleFrame(2, 4096)));
}

TEST(Validation, ImagePixelsBounded) {
  ValidationLimits limits;
  limits.max_image_pixels = 100;
  EXPECT_FALSE(validate(sampleFrame(10, 10), limits));
  expectField(sampleFrame(11, 10), "image.width", limits);
  CameraModel cam = sampleHello().camera;
  limits.max_image_pixels = uint64_t{cam.width} * cam.height - 1;
  const Status e = validateCamera(cam, "camera", limits);
  ASSERT_TRUE(e);
  EXPECT_NE(e->reason.find("pixels"), std::string::npos) << e->reason;
  // The default: a 2048 x 2048 frame (8 MiB), not a 4096 x 4096 one (32 MiB).
  EXPECT_FALSE(validateImageSize(2048, 2048, "image"));
  EXPECT_TRUE(validateImageSize(4096, 4096, "image"));
}

TEST(Validation, ImageNotEmpty) {
  DepthFrame f = sampleFrame(0, 0);
  expectField(f, "image.width");
}

TEST(Validation, DepthSizeEqualsWidthTimesHeight) {
  DepthFrame f = sampleFrame(16, 8);
  f.image.depth_mm.pop_back();
  expectField(f, "image.depth_mm");
  f.image.depth_mm.resize(16 * 8 + 5);
  expectField(f, "image.depth_mm");
}

TEST(Validation, CameraImageSize) {
  UavHello h = sampleHello();
  h.camera.width = 5000;
  expectField(h, "camera.width");
  h = sampleHello();
  h.camera.height = 0;
  expectField(h, "camera.height");
}

TEST(Validation, FocalLengthsFiniteAndPositive) {
  UavHello h = sampleHello();
  h.camera.fx = kNaN;
  expectField(h, "camera.fx");
  h = sampleHello();
  h.camera.fy = -1.0;
  expectField(h, "camera.fy");
  h = sampleHello();
  h.camera.fx = 0.0;
  expectField(h, "camera.fx");
  h = sampleHello();
  h.camera.fy = kInf;
  expectField(h, "camera.fy");
}

TEST(Validation, PrincipalPointInsideImage) {
  UavHello h = sampleHello();
  h.camera.cx = 752.0;  // width: one past the last pixel
  expectField(h, "camera.cx");
  h = sampleHello();
  h.camera.cy = -0.5;
  expectField(h, "camera.cy");
  h = sampleHello();
  h.camera.cx = kNaN;
  expectField(h, "camera.cx");
}

TEST(Validation, RangesOrderedAndBounded) {
  UavHello h = sampleHello();
  h.camera.min_range_m = 0.0;
  expectField(h, "camera.min_range");
  h = sampleHello();
  h.camera.max_range_m = h.camera.min_range_m;
  expectField(h, "camera.max_range");
  h = sampleHello();
  h.camera.max_range_m = 100.5;
  expectField(h, "camera.max_range");
  h = sampleHello();
  h.camera.max_range_m = kNaN;
  expectField(h, "camera.max_range");
  h.camera.max_range_m = 100.0;
  EXPECT_FALSE(validate(h));
}

TEST(Validation, QuaternionNearUnitNorm) {
  DepthFrame f = sampleFrame(2, 2);
  f.T_W_B.rotation.coeffs() *= 1.002;
  expectField(f, "T_W_B.rotation");
  f.T_W_B.rotation = Eigen::Quaterniond(0, 0, 0, 0);
  expectField(f, "T_W_B.rotation");
  f.T_W_B.rotation = Eigen::Quaterniond::Identity();
  f.T_W_B.rotation.coeffs() *= 1.0005;  // inside the 1e-3 tolerance
  EXPECT_FALSE(validate(f));
  f.T_W_B.rotation.w() = kNaN;
  expectField(f, "T_W_B.rotation.w");
  UavHello h = sampleHello();
  h.camera.T_B_C.rotation.coeffs() *= 0.99;
  expectField(h, "camera.T_B_C.rotation");
}

TEST(Validation, CoordinatesFiniteAndInsideBound) {
  DepthFrame f = sampleFrame(2, 2);
  f.T_W_B.translation.x() = kNaN;
  expectField(f, "T_W_B.translation.x");
  f = sampleFrame(2, 2);
  f.T_W_B.translation.z() = 2e4;
  expectField(f, "T_W_B.translation.z");
  ValidationLimits tight;
  tight.coordinate_bound_m = 50.0;
  f = sampleFrame(2, 2);
  f.T_W_B.translation.y() = -60.0;
  expectField(f, "T_W_B.translation.y", tight);
  EXPECT_FALSE(validate(f));  // fine under the default bound
}

TEST(Validation, ProtocolVersionMismatchGivesBothVersions) {
  UavHello h = sampleHello();
  h.protocol_version = kProtocolVersion + 6;
  Status e = validate(h);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->field, "protocol_version");
  EXPECT_NE(e->reason.find(std::to_string(kProtocolVersion + 6)), std::string::npos);
  EXPECT_NE(e->reason.find("version " + std::to_string(kProtocolVersion)), std::string::npos);
}

TEST(Validation, SequenceNumbersStrictlyIncreasePerUav) {
  SequenceTracker tracker;
  EXPECT_FALSE(tracker.accept(1, 5));
  EXPECT_FALSE(tracker.accept(2, 1));  // another UAV has its own counter
  EXPECT_FALSE(tracker.accept(1, 6));
  Status repeat = tracker.accept(1, 6);
  ASSERT_TRUE(repeat);
  EXPECT_EQ(repeat->field, "seq");
  Status back = tracker.accept(1, 2);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->field, "seq");
  EXPECT_EQ(tracker.last(1), 6u);  // rejected numbers do not move the counter
  tracker.reset(1);
  EXPECT_FALSE(tracker.has(1));
  EXPECT_FALSE(tracker.accept(1, 1));
}

TEST(Validation, ASequenceNumberFarAheadIsRefusedAndBlocksNothing) {
  SequenceTracker tracker(1000);
  EXPECT_FALSE(tracker.accept(1, 10));
  // One forged number near 2^63 would make every later genuine frame "not greater".
  Status forged = tracker.accept(1, (uint64_t{1} << 63) - 1);
  ASSERT_TRUE(forged);
  EXPECT_EQ(forged->field, "seq");
  EXPECT_NE(forged->reason.find("at most 1000"), std::string::npos) << forged->reason;
  EXPECT_FALSE(tracker.accept(1, 11));
  EXPECT_FALSE(tracker.accept(1, 1011));  // exactly the window
  EXPECT_TRUE(tracker.accept(1, 2012));
  EXPECT_TRUE(tracker.accept(2, 1001));  // a first number counts from 0
  EXPECT_FALSE(tracker.accept(2, 1000));
  EXPECT_EQ(SequenceTracker::kDefaultMaxJump, 100000u);
}

TEST(Validation, WaypointCountLimit) {
  ValidationLimits limits;
  limits.max_waypoints = 4;
  expectField(samplePath(5), "waypoints", limits);
  EXPECT_FALSE(validate(samplePath(4), limits));
}

TEST(Validation, WaypointFieldsFiniteAndBounded) {
  PathAssignment p = samplePath(4);
  p.waypoints[2].yaw_rad = kNaN;
  expectField(p, "waypoints[2].yaw");
  p = samplePath(4);
  p.waypoints[1].position_W.z() = -1e5;
  expectField(p, "waypoints[1].z");
  p = samplePath(4);
  p.waypoints[3].position_W.x() = kInf;
  expectField(p, "waypoints[3].x");
  for (double bad : {-0.5, kNaN, kInf, 1e6}) {
    p = samplePath(4);
    p.waypoints[1].hold_s = bad;
    expectField(p, "waypoints[1].hold_s");
  }
  p = samplePath(4);
  p.waypoints[1].hold_s = 12.5;
  EXPECT_FALSE(validate(p, ValidationLimits()));
}

TEST(Validation, UavIdRange) {
  ValidationLimits limits;
  limits.max_uav_id = 15;
  UavHello h = sampleHello();
  h.uav_id = 16;
  expectField(h, "uav_id", limits);
  DepthFrame f = sampleFrame(2, 2);
  f.uav_id = 256;
  expectField(f, "uav_id");
  UavState s = sampleState();
  s.uav_id = 1000;
  expectField(s, "uav_id");
  PathAssignment p = samplePath();
  p.uav_id = 300;
  expectField(p, "uav_id");
  StepDone d = sampleStepDone();
  d.uav_id = 999;
  expectField(d, "uav_id");
}

TEST(Validation, EnumRanges) {
  UavState s = sampleState();
  s.status = static_cast<UavStatus>(kUavStatusCount);
  expectField(s, "status");
  MissionState m = sampleMission();
  m.phase = static_cast<MissionPhase>(200);
  expectField(m, "phase");
}

TEST(Validation, VelocityFiniteAndBounded) {
  UavState s = sampleState();
  s.velocity_W.y() = kNaN;
  expectField(s, "velocity_W.y");
  s = sampleState();
  s.velocity_W.x() = -150.0;
  expectField(s, "velocity_W.x");
}

TEST(Validation, DistanceFlownFiniteAndNonNegative) {
  UavState s = sampleState();
  s.distance_flown_m = -1.0;
  expectField(s, "distance_flown_m");
  s.distance_flown_m = kNaN;
  expectField(s, "distance_flown_m");
}

TEST(Validation, StateOrientation) {
  UavState s = sampleState();
  s.T_W_B.rotation.x() = kInf;
  expectField(s, "T_W_B.rotation.x");
}

TEST(Validation, SimTimesNonNegative) {
  DepthFrame f = sampleFrame(2, 2);
  f.stamp_ns = -1;
  expectField(f, "stamp_ns");
  UavState s = sampleState();
  s.stamp_ns = -5;
  expectField(s, "stamp_ns");
  MissionState m = sampleMission();
  m.sim_time_ns = -1;
  expectField(m, "sim_time_ns");
  ClockTick t = sampleTick();
  t.sim_time_ns = -100;
  expectField(t, "sim_time_ns");
}

TEST(Validation, ClockStepPositive) {
  ClockTick t = sampleTick();
  t.step_ns = 0;
  expectField(t, "step_ns");
}

TEST(Validation, ClockHoldAndPlanRefs) {
  ClockTick t = sampleTick();
  t.hold_ns = -1;
  expectField(t, "hold_ns");
  t = sampleTick();
  t.plans[1].uav_id = 400;
  expectField(t, "plans[1].uav_id");
  t = sampleTick();
  t.plans.resize(kMaxPlanRefs + 1);
  expectField(t, "plans");
}

TEST(Validation, StepDoneCarriesItsOwnValidState) {
  StepDone d = sampleStepDone();
  d.state.uav_id = d.uav_id + 1;
  expectField(d, "state.uav_id");
  d = sampleStepDone();
  d.state.distance_flown_m = kNaN;
  expectField(d, "state.distance_flown_m");
}

TEST(Validation, FrameMustMatchRegisteredCamera) {
  const CameraModel cam = sampleCamera();
  EXPECT_FALSE(validateFrameMatchesCamera(sampleFrame(752, 434), cam));
  Status e = validateFrameMatchesCamera(sampleFrame(640, 434), cam);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->field, "image.width");
  e = validateFrameMatchesCamera(sampleFrame(752, 480), cam);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->field, "image.height");
}

}  // namespace
}  // namespace gs::protocol
