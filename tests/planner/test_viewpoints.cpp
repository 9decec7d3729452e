#include "gs/planner/viewpoints/viewpoints.h"

#include "planner_test_layers.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gs::planner {
namespace {

using mapping::VoxelState;
using test::makeWorld;

constexpr double kVoxel = 0.3;
constexpr double kPi = 3.14159265358979323846;

// Free space x < 10, a wall at 10 <= x < 10.6 whose face has a half-scanned (checkerboard of
// occupied/unknown) patch, unknown behind the wall; a pillar and an unknown box in front of part
// of the patch, so some nominal poses are invalid and alternatives are needed.
VoxelState wallScene(const Eigen::Vector3d& c) {
  if (c.x() >= 10.6) return VoxelState::kUnknown;
  if (c.x() >= 10.0) {
    const bool patch = c.y() > 1.0 && c.y() < 11.0 && c.z() > 2.0 && c.z() < 6.0;
    const int iy = static_cast<int>(std::floor(c.y() / kVoxel));
    const int iz = static_cast<int>(std::floor(c.z() / kVoxel));
    if (patch && c.x() < 10.3 && ((iy + iz) % 2 == 0)) return VoxelState::kUnknown;
    return VoxelState::kOccupied;
  }
  if (c.z() < 0.0) return VoxelState::kOccupied;                                 // ground
  if (std::hypot(c.x() - 5.3, c.y() - 4.0) < 0.4) return VoxelState::kOccupied;  // pillar
  if (c.x() > 4.5 && c.x() < 6.0 && c.y() > 7.5 && c.y() < 8.1 && c.z() > 3.3 && c.z() < 4.2)
    return VoxelState::kUnknown;
  return VoxelState::kEmpty;
}

test::TestWorld makeWall() {
  const Aabb bounds = test::box({0.0, 0.0, 0.0}, {12.0, 12.0, 8.0});
  return makeWorld(kVoxel, bounds, {-2, -2, -2}, {42, 42, 28}, wallScene);
}

TEST(Viewpoints, FlatWallGivesPosesOnTheFreeSideFacingIt) {
  const test::TestWorld w = makeWall();
  ASSERT_GT(w.ises.size(), 20u);
  ViewpointConfig config;
  const ViewpointResult r = generateViewpoints(*w.view, w.ises, config);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  ASSERT_GT(r.viewpoints.size(), w.ises.size() / 2);
  EXPECT_EQ(r.viewpoints.size() + r.unreachable.size(), w.ises.size());
  EXPECT_GT(r.alternatives_used, 0u);  // the pillar and the unknown box block some
  std::size_t nominal = 0;
  for (const Viewpoint& v : r.viewpoints) {
    ASSERT_EQ(v.source_ises.size(), 1u);
    const IseInput& ise = w.ises[v.source_ises[0]];
    const Eigen::Vector3d& p = v.pose.position_W;
    EXPECT_LT(p.x(), 10.0 - 1.0);  // free side, clear of the wall
    const double dist = (p - ise.position_W).norm();
    if (v.nominal) {
      ++nominal;
      EXPECT_NEAR(dist, config.delta_pose, 1e-9);
      EXPECT_TRUE(v.direction_W.isApprox(ise.n_v.normalized(), 1e-9));
    }
    EXPECT_GE(dist, config.camera.min_range);
    EXPECT_LE(dist, config.camera.max_range);
    // Facing the wall: the yaw faces the ISE, and a face-on ISE is looked at along +x.
    EXPECT_NEAR(wrapAngle(v.pose.yaw - yawFacing(p, ise.position_W)), 0.0, 1e-9);
    if (ise.position_W.y() > 4 && ise.position_W.y() < 8 && v.nominal) {
      EXPECT_LT(std::abs(wrapAngle(v.pose.yaw)), 40.0 * kPi / 180.0);
    }
    EXPECT_TRUE(config.camera.sees(v.pose, ise.position_W));
  }
  EXPECT_GT(nominal, r.viewpoints.size() / 3);
}

TEST(Viewpoints, NoPoseIsInOccupiedOrUnknownSpaceOrTooClose) {
  const test::TestWorld w = makeWall();
  for (double delta : {4.7, 2.0, 6.5}) {
    ViewpointConfig config;
    config.delta_pose = delta;
    const ViewpointResult r = generateViewpoints(*w.view, w.ises, config);
    ASSERT_TRUE(r.status.ok());
    for (const Viewpoint& v : r.viewpoints) {
      const Eigen::Vector3d& p = v.pose.position_W;
      EXPECT_TRUE(w.sphereEmpty(p, 1.0)) << p.transpose();
      EXPECT_GE(p.z(), 0.5);
      EXPECT_TRUE(w.view->bounds().contains(p));
    }
    const std::vector<Viewpoint> merged =
        aggregateViewpoints(*w.view, w.ises, r.viewpoints, config);
    for (const Viewpoint& v : merged) EXPECT_TRUE(w.sphereEmpty(v.pose.position_W, 1.0));
  }
}

TEST(Viewpoints, FloorIsesGetFlattenedPosesAHorizontalCameraSees) {
  // Known free space over a ground plane up to x = 6 m; beyond it nothing was seen. The ISEs on
  // the ground along the frontier have n_v pointing up: straight above them a horizontal camera
  // cannot see them, so the pose must be flattened to the vertical FOV.
  const Aabb bounds = test::box({0, 0, 0}, {12, 8, 6});
  auto floor = [](const Eigen::Vector3d& c) {
    if (c.x() > 6.0) return VoxelState::kUnknown;
    return c.z() < 0.0 ? VoxelState::kOccupied : VoxelState::kEmpty;
  };
  const test::TestWorld w = makeWorld(kVoxel, bounds, {-4, -4, -3}, {44, 30, 22}, floor);
  std::size_t steep = 0;
  for (const IseInput& i : w.ises) steep += i.n_v.normalized().z() > 0.7;
  ASSERT_GT(steep, 10u);
  ViewpointConfig config;
  const ViewpointResult r = generateViewpoints(*w.view, w.ises, config);
  ASSERT_TRUE(r.status.ok());
  EXPECT_GT(r.viewpoints.size(), w.ises.size() / 2);
  for (const Viewpoint& v : r.viewpoints) {
    const IseInput& ise = w.ises[v.source_ises[0]];
    EXPECT_TRUE(config.camera.sees(v.pose, ise.position_W, config.fov_margin_deg));
    EXPECT_GT(v.pose.position_W.z(), ise.position_W.z());
    EXPECT_LT(v.pose.position_W.x(), 6.0 - 1.0);  // stays over the known floor
    EXPECT_TRUE(w.sphereEmpty(v.pose.position_W, 1.0));
  }
}

// A wall (x >= 10) the fleet has scanned only up to 4 m: above that, and in front of it above
// 4 m, nothing is known.
test::TestWorld halfScannedWall() {
  const Aabb bounds = test::box({0, 0, 0}, {12, 8, 12});
  auto scanned = [](const Eigen::Vector3d& c) {
    if (c.z() > 4.0) return VoxelState::kUnknown;
    if (c.x() >= 10.0) return c.x() < 10.6 ? VoxelState::kOccupied : VoxelState::kUnknown;
    return c.z() < 0.0 ? VoxelState::kOccupied : VoxelState::kEmpty;
  };
  return makeWorld(kVoxel, bounds, {-4, -4, -3}, {44, 30, 44}, scanned);
}

// Its ISEs along the top of the known face, away from the wall's ends.
bool onUpperFrontier(const IseInput& i) {
  return i.position_W.x() > 9.0 && i.position_W.z() > 3.0 && i.position_W.y() > 2.0 &&
         i.position_W.y() < 6.0;
}

// Viewpoints for `ises` with the default config: every ISE gets one, and it sees its ISE.
ViewpointResult posesSeeingEach(const test::TestWorld& w, const std::vector<IseInput>& ises) {
  const ViewpointConfig config;
  ViewpointResult r = generateViewpoints(*w.view, ises, config);
  EXPECT_TRUE(r.status.ok());
  EXPECT_EQ(r.viewpoints.size(), ises.size());
  for (const Viewpoint& v : r.viewpoints) {
    EXPECT_TRUE(
        config.camera.sees(v.pose, ises[v.source_ises[0]].position_W, config.fov_margin_deg));
  }
  return r;
}

TEST(Viewpoints, UpperFrontierIsesAreSeenFromBelow) {
  // The ISEs along the top of the known face point up and away, where space is unknown; only a
  // pose below them, looking up at the top of the vertical FOV, lies in known free space (the
  // statue's upper frontier ended missions early).
  const test::TestWorld w = halfScannedWall();
  std::vector<IseInput> upper;
  for (const IseInput& i : w.ises) {
    if (onUpperFrontier(i)) upper.push_back(i);
  }
  ASSERT_GT(upper.size(), 5u);
  const ViewpointResult r = posesSeeingEach(w, upper);
  for (const Viewpoint& v : r.viewpoints) {
    EXPECT_LT(v.pose.position_W.z() + 1.0, 4.0);  // its sphere stays in the scanned space
    EXPECT_TRUE(w.sphereEmpty(v.pose.position_W, 1.0));
  }
}

TEST(Viewpoints, UpwardPointingFrontierIsesAreSeenFromBelowAround) {
  // The same half-scanned wall, but the top row's n_v points up into the unknown (as for a lone
  // UAV on the statue, whose camera mapped little above itself), tilted sideways along the
  // wall. No pose along or above n_v is known; one below, from some azimuth, is.
  const test::TestWorld w = halfScannedWall();
  std::vector<IseInput> upper;
  for (IseInput i : w.ises) {
    if (!onUpperFrontier(i)) continue;
    i.n_v = Eigen::Vector3d(0.0, 0.35, 1.0).normalized();
    upper.push_back(i);
  }
  ASSERT_GT(upper.size(), 5u);
  const ViewpointResult r = posesSeeingEach(w, upper);
  for (const Viewpoint& v : r.viewpoints) {
    const IseInput& ise = upper[v.source_ises[0]];
    EXPECT_LT(v.pose.position_W.z(), ise.position_W.z());
    EXPECT_LT(v.pose.position_W.x() + 1.0, 10.0);  // in front of the wall, clear of it
    EXPECT_TRUE(w.sphereEmpty(v.pose.position_W, 1.0));
  }
}

TEST(Viewpoints, IsesWithoutAnyValidPoseAreReported) {
  // A closed, known pocket: free voxels inside an occupied shell with an unknown core face.
  const Aabb bounds = test::box({0, 0, 0}, {6, 6, 6});
  auto pocket = [](const Eigen::Vector3d& c) {
    const double d = (c - Eigen::Vector3d(3, 3, 3)).cwiseAbs().maxCoeff();
    if (d < 0.3) return VoxelState::kUnknown;
    if (d < 0.6) return VoxelState::kEmpty;
    return VoxelState::kOccupied;
  };
  const test::TestWorld w = makeWorld(kVoxel, bounds, {0, 0, 0}, {20, 20, 20}, pocket);
  ASSERT_FALSE(w.ises.empty());
  const ViewpointResult r = generateViewpoints(*w.view, w.ises, ViewpointConfig());
  ASSERT_TRUE(r.status.ok());
  EXPECT_TRUE(r.viewpoints.empty());
  EXPECT_EQ(r.unreachable.size(), w.ises.size());
}

// A wall (x >= 10) whose face has been seen only below z = 4, the free space in front of it
// known up to `free_top` (unknown above): the ISEs along the seen face's top edge have the
// unseen face above them.
test::TestWorld wallSeenBelow(double free_top) {
  const Aabb bounds = test::box({0, 0, 0}, {12, 8, 12});
  auto state = [free_top](const Eigen::Vector3d& c) {
    if (c.x() >= 10.0) {
      if (c.x() >= 10.6 || c.z() > 4.0) return VoxelState::kUnknown;
      return VoxelState::kOccupied;
    }
    if (c.z() < 0.0) return VoxelState::kOccupied;
    return c.z() < free_top ? VoxelState::kEmpty : VoxelState::kUnknown;
  };
  test::TestWorld w = makeWorld(kVoxel, bounds, {-4, -4, -3}, {44, 30, 44}, state);
  for (IseInput& i : w.ises) i.frontier_W = mapping::iseFrontierDirection(*w.layer, i.voxel, i.n_v);
  return w;
}

// The top-edge ISEs of the wall's seen face, away from the wall's ends. Their n_v leans up
// towards the unknown face; it is set to the wall's normal so that the nominal candidate is a
// horizontal look (a tilted n_v starts with poses the shift cannot raise: the camera does not
// pitch, and they look down at the edge of the vertical FOV already).
std::vector<IseInput> topEdge(const test::TestWorld& w) {
  std::vector<IseInput> out;
  for (IseInput i : w.ises) {
    const Eigen::Vector3d& p = i.position_W;
    if (!(p.x() > 9.0 && p.z() > 3.0 && p.z() < 4.5 && p.y() > 2.0 && p.y() < 6.0)) continue;
    i.n_v = -Eigen::Vector3d::UnitX();
    out.push_back(i);
  }
  return out;
}

TEST(Viewpoints, FrontierShiftAimsPastTheIseAtTheUnseenSurface) {
  const test::TestWorld w = wallSeenBelow(10.0);
  const std::vector<IseInput> edge = topEdge(w);
  ASSERT_GT(edge.size(), 5u);
  for (const IseInput& i : edge) EXPECT_GT(i.frontier_W.z(), 0.7);  // the unseen face is above
  ViewpointConfig centred;
  ViewpointConfig shifted;
  shifted.frontier_shift = 0.5;
  const ViewpointResult a = generateViewpoints(*w.view, edge, centred);
  const ViewpointResult b = generateViewpoints(*w.view, edge, shifted);
  ASSERT_TRUE(b.status.ok()) << b.status.message;
  ASSERT_EQ(a.viewpoints.size(), edge.size());
  ASSERT_EQ(b.viewpoints.size(), edge.size());
  const double half_height = std::tan((30.0 - shifted.fov_margin_deg) * kPi / 180.0);
  for (std::size_t k = 0; k < edge.size(); ++k) {
    const Viewpoint& va = a.viewpoints[k];
    const Viewpoint& vb = b.viewpoints[k];
    const IseInput& ise = edge[vb.source_ises[0]];
    // The same candidate, moved across the line of sight along the frontier direction by half
    // the image's half-height at the candidate's distance; the ISE still in view.
    ASSERT_TRUE(va.direction_W.isApprox(vb.direction_W, 1e-12));
    const Eigen::Vector3d& dir = vb.direction_W;
    const Eigen::Vector3d t = (ise.frontier_W - ise.frontier_W.dot(dir) * dir).normalized();
    const double d = (va.pose.position_W - ise.position_W).norm();
    const double s = 0.5 * d * half_height;
    EXPECT_TRUE((vb.pose.position_W - va.pose.position_W).isApprox(s * t, 1e-9));
    EXPECT_GT(vb.pose.position_W.z(), va.pose.position_W.z() + 0.5);
    EXPECT_TRUE(shifted.camera.sees(vb.pose, ise.position_W, shifted.fov_margin_deg));
    EXPECT_TRUE(w.sphereEmpty(vb.pose.position_W, 1.0));
    // The frame reaches farther up the unseen face than the centred one.
    const Eigen::Vector3d unseen(10.0, ise.position_W.y(), ise.position_W.z() + 3.0);
    EXPECT_FALSE(centred.camera.sees(va.pose, unseen));
    EXPECT_TRUE(shifted.camera.sees(vb.pose, unseen));
  }
}

TEST(Viewpoints, FrontierShiftFallsBackToTheCentredPoseWhereTheShiftedOneIsNotFree) {
  // Free space known only up to 6 m: the shifted poses' spheres would reach into the unknown.
  const test::TestWorld w = wallSeenBelow(6.0);
  const std::vector<IseInput> edge = topEdge(w);
  ASSERT_GT(edge.size(), 5u);
  ViewpointConfig shifted;
  shifted.frontier_shift = 0.9;
  const ViewpointResult a = generateViewpoints(*w.view, edge, ViewpointConfig());
  const ViewpointResult b = generateViewpoints(*w.view, edge, shifted);
  ASSERT_EQ(a.viewpoints.size(), edge.size());
  ASSERT_EQ(b.viewpoints.size(), edge.size());
  for (std::size_t k = 0; k < edge.size(); ++k) {
    EXPECT_TRUE(b.viewpoints[k].pose.position_W.isApprox(a.viewpoints[k].pose.position_W, 1e-12));
    EXPECT_TRUE(w.sphereEmpty(b.viewpoints[k].pose.position_W, 1.0));
  }
  // With the space above known, the same shift is taken.
  const test::TestWorld open = wallSeenBelow(10.0);
  const std::vector<IseInput> open_edge = topEdge(open);
  const ViewpointResult c = generateViewpoints(*open.view, open_edge, shifted);
  ASSERT_EQ(c.viewpoints.size(), open_edge.size());
  for (const Viewpoint& v : c.viewpoints)
    EXPECT_GT(v.pose.position_W.z(), open_edge[v.source_ises[0]].position_W.z() + 2.0);
}

TEST(Viewpoints, FrontierShiftIgnoresIsesWithoutAFrontierDirection) {
  test::TestWorld w = wallSeenBelow(10.0);
  std::vector<IseInput> edge = topEdge(w);
  ASSERT_FALSE(edge.empty());
  for (IseInput& i : edge) i.frontier_W.setZero();
  ViewpointConfig shifted;
  shifted.frontier_shift = 0.5;
  const ViewpointResult a = generateViewpoints(*w.view, edge, ViewpointConfig());
  const ViewpointResult b = generateViewpoints(*w.view, edge, shifted);
  ASSERT_EQ(a.viewpoints.size(), b.viewpoints.size());
  for (std::size_t k = 0; k < a.viewpoints.size(); ++k)
    EXPECT_TRUE(b.viewpoints[k].pose.position_W.isApprox(a.viewpoints[k].pose.position_W, 1e-12));
}

// A PlannerMap where everything is free: aggregation tests need no geometry.
class OpenMap final : public PlannerMap {
 public:
  bool isPoseFree(const Eigen::Vector3d& p) const override { return p.allFinite(); }
  double motionResolution() const override { return 0.15; }
  bool isLineOfSightClear(const Eigen::Vector3d&, const mapping::GlobalVoxelIndex&) const override {
    return true;
  }
  const Aabb& bounds() const override { return bounds_; }
  double voxelSize() const override { return 0.3; }

 private:
  Aabb bounds_;
};

Viewpoint makeVp(const Eigen::Vector3d& p, double yaw_deg, std::uint32_t ise) {
  Viewpoint v;
  v.pose.position_W = p;
  v.pose.yaw = yaw_deg * kPi / 180.0;
  v.direction_W = -Eigen::Vector3d(std::cos(v.pose.yaw), std::sin(v.pose.yaw), 0.0);
  v.source_ises = {ise};
  return v;
}

TEST(Viewpoints, AggregationMergesExactlyNearParallelPairs) {
  OpenMap map;
  std::vector<IseInput> ises(8);
  // Each ISE sits 4 m in front of its pose, in its viewing direction.
  std::vector<Viewpoint> vps = {
      makeVp({0, 0, 2}, 0, 0),         // A
      makeVp({0.3, 0, 2}, 10, 1),      // B: near A, 10° apart  -> merges with A
      makeVp({0, 0.3, 2}, 90, 2),      // C: near A, 90° apart  -> alone
      makeVp({3, 0, 2}, 0, 3),         // D: parallel to A, 3 m away -> alone
      makeVp({10, 10, 2}, 175, 4),     // E
      makeVp({10, 10.2, 2}, -175, 5),  // F: near E, 10° apart across ±180° -> merges with E
      makeVp({20, 0, 2}, 0, 6),        // G
      makeVp({20, 0.2, 2}, 180, 7),    // H: near G but opposite -> alone
  };
  for (std::size_t i = 0; i < vps.size(); ++i) {
    ises[i].position_W = vps[i].pose.position_W - 4.0 * vps[i].direction_W;
    ises[i].voxel = mapping::GlobalVoxelIndex(int(i), 0, 0);
  }
  ViewpointConfig config;
  config.merge_distance = 0.5;
  config.merge_angle_deg = 20.0;
  config.fov_margin_deg = 0.0;
  const std::vector<Viewpoint> out = aggregateViewpoints(map, ises, vps, config);
  ASSERT_EQ(out.size(), 6u);
  EXPECT_EQ(out[0].source_ises, (std::vector<std::uint32_t>{0, 1}));
  EXPECT_TRUE(out[0].pose.position_W.isApprox(Eigen::Vector3d(0.15, 0, 2)));
  EXPECT_NEAR(out[0].pose.yaw, 5.0 * kPi / 180.0, 1e-9);
  EXPECT_EQ(out[1].source_ises, (std::vector<std::uint32_t>{2}));
  EXPECT_EQ(out[2].source_ises, (std::vector<std::uint32_t>{3}));
  EXPECT_EQ(out[3].source_ises, (std::vector<std::uint32_t>{4, 5}));
  EXPECT_NEAR(std::abs(out[3].pose.yaw), kPi, 1e-9);  // circular mean of 175° and -175°
  EXPECT_EQ(out[4].source_ises, (std::vector<std::uint32_t>{6}));
  EXPECT_EQ(out[5].source_ises, (std::vector<std::uint32_t>{7}));
  // Aggregation is idempotent on its own output.
  EXPECT_EQ(aggregateViewpoints(map, ises, out, config).size(), out.size());
}

TEST(Viewpoints, InvalidInputsGiveEmptyResultsOrErrors) {
  const test::TestWorld w = makeWall();
  const ViewpointResult empty = generateViewpoints(*w.view, {}, ViewpointConfig());
  EXPECT_TRUE(empty.status.ok());
  EXPECT_TRUE(empty.viewpoints.empty());
  std::vector<IseInput> bad(3);
  bad[0].position_W = Eigen::Vector3d(std::nan(""), 1, 1);
  bad[0].n_v = Eigen::Vector3d(-1, 0, 0);
  bad[1].position_W = Eigen::Vector3d(9.85, 6, 4);
  bad[1].n_v = Eigen::Vector3d::Zero();  // no direction
  bad[2].position_W = Eigen::Vector3d(9.85, 6, 4);
  bad[2].n_v = Eigen::Vector3d(std::numeric_limits<double>::infinity(), 0, 0);
  const ViewpointResult r = generateViewpoints(*w.view, bad, ViewpointConfig());
  EXPECT_TRUE(r.status.ok());
  EXPECT_TRUE(r.viewpoints.empty());
  EXPECT_EQ(r.unreachable.size(), 3u);
  ViewpointConfig broken;
  broken.camera.max_range = 1.0;  // below min_range
  EXPECT_FALSE(generateViewpoints(*w.view, w.ises, broken).status.ok());
  broken = ViewpointConfig();
  broken.delta_pose = std::nan("");
  EXPECT_FALSE(validate(broken).ok());
  for (double shift : {-0.1, 1.0, std::nan("")}) {
    broken = ViewpointConfig();
    broken.frontier_shift = shift;
    EXPECT_FALSE(validate(broken).ok()) << shift;
  }
}

}  // namespace
}  // namespace gs::planner
