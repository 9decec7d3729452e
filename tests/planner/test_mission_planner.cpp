// coveringMembers: the subset of a cluster's poses a UAV flies to; MissionPlanner's config checks;
// exploration of a map with no surface, and of frontiers near ISEs without a pose; legs routed
// around where other UAVs will stay (KeepOut).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "analytic_scene.h"
#include "gs/planner/mission_planner.h"

namespace gs::planner {
namespace {

Cluster clusterOf(std::vector<std::uint32_t> members,
                  const std::vector<std::vector<std::uint32_t>>& visible) {
  Cluster c;
  c.viewpoints = std::move(members);
  for (std::uint32_t vp : c.viewpoints)
    c.covered.insert(c.covered.end(), visible[vp].begin(), visible[vp].end());
  std::sort(c.covered.begin(), c.covered.end());
  c.covered.erase(std::unique(c.covered.begin(), c.covered.end()), c.covered.end());
  return c;
}

TEST(CoveringMembers, SkipsPosesWhoseIsesOthersAlreadySee) {
  // Pose 1 sees everything 0 and 2 see; 3 adds ISE 9 only.
  const std::vector<std::vector<std::uint32_t>> visible = {{1, 2}, {1, 2, 3, 4, 5}, {4, 5}, {5, 9}};
  const Cluster c = clusterOf({0, 1, 2, 3}, visible);
  EXPECT_EQ(coveringMembers(c, visible, 0), (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(coveringMembers(c, visible, 1), (std::vector<int>{1, 3}));
  EXPECT_EQ(coveringMembers(c, visible, 2), (std::vector<int>{2, 1, 3}));
}

TEST(CoveringMembers, CoversTheClusterGainFromAnyEntry) {
  std::vector<std::vector<std::uint32_t>> visible;
  for (std::uint32_t q = 0; q < 12; ++q) visible.push_back({q, q + 1, q + 2, 40 + q % 3});
  std::vector<std::uint32_t> members;
  for (std::uint32_t q = 0; q < 12; ++q) members.push_back(q);
  const Cluster c = clusterOf(members, visible);
  for (int entry = 0; entry < 12; ++entry) {
    const std::vector<int> picked = coveringMembers(c, visible, entry);
    ASSERT_FALSE(picked.empty());
    EXPECT_EQ(picked.front(), entry);
    EXPECT_LT(picked.size(), members.size());
    std::vector<std::uint32_t> seen;
    for (int m : picked) seen.insert(seen.end(), visible[m].begin(), visible[m].end());
    std::sort(seen.begin(), seen.end());
    seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
    EXPECT_EQ(seen, c.covered) << "entry " << entry;
  }
}

TEST(CoveringMembers, StopsWhenTheNextMemberAddsTooFewIses) {
  // From 0: pose 1 adds three ISEs, pose 3 one more (ISE 9), pose 2 nothing new after 1.
  const std::vector<std::vector<std::uint32_t>> visible = {{1, 2}, {1, 2, 3, 4, 5}, {4, 5}, {5, 9}};
  const Cluster c = clusterOf({0, 1, 2, 3}, visible);
  EXPECT_EQ(coveringMembers(c, visible, 0, 1), (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(coveringMembers(c, visible, 0, 2), (std::vector<int>{0, 1}));
  EXPECT_EQ(coveringMembers(c, visible, 0, 3), (std::vector<int>{0, 1}));
  EXPECT_EQ(coveringMembers(c, visible, 0, 4), (std::vector<int>{0}));
  // The entry is always flown, and a threshold below 1 means 1.
  EXPECT_EQ(coveringMembers(c, visible, 3, 100), (std::vector<int>{3}));
  EXPECT_EQ(coveringMembers(c, visible, 0, 0), coveringMembers(c, visible, 0, 1));
}

TEST(CoveringMembers, SingleMemberAndEmptySets) {
  const std::vector<std::vector<std::uint32_t>> visible = {{}, {}};
  const Cluster c = clusterOf({0, 1}, visible);
  EXPECT_EQ(coveringMembers(c, visible, 1), (std::vector<int>{1}));
}

// The error names the field; a planner made from a bad config says so, and so does each plan.
void expectRefused(const MissionPlannerConfig& c, const std::string& field) {
  const Status s = validate(c);
  EXPECT_FALSE(s.ok()) << field;
  EXPECT_NE(s.message.find(field), std::string::npos) << s.message;
  MissionPlanner p(c);
  EXPECT_FALSE(p.status().ok()) << field;
  mapping::Mapper::Config mc;
  mc.layer.bounds.max = Eigen::Vector3d(4, 4, 4);
  const mapping::Mapper map(mc);
  const FleetPlan plan = p.plan(map, {UavPlanningInput{1, {}, true, false, {}}});
  EXPECT_FALSE(plan.status.ok()) << field;
  EXPECT_TRUE(plan.paths.empty());
}

TEST(MissionPlannerConfig, BadAlgorithmFirstClusterShiftThresholdOrFractionIsRefused) {
  MissionPlannerConfig c;
  EXPECT_EQ(c.first_cluster, "tour");  // the library default is the paper's order
  EXPECT_TRUE(validate(c).ok()) << validate(c).message;
  EXPECT_TRUE(MissionPlanner(c).status().ok());
  c.first_cluster = "best";
  EXPECT_TRUE(validate(c).ok());
  c.first_cluster = "nearest";
  expectRefused(c, "first_cluster");
  c.first_cluster = "tour";
  c.algorithm = "greedy";
  expectRefused(c, "algorithm");
  c.algorithm = "tsga";
  EXPECT_EQ(c.viewpoints.frontier_shift, 0.0);  // centred viewpoints, as in the paper
  for (double shift : {-0.5, 1.0, std::nan("")}) {
    c.viewpoints.frontier_shift = shift;
    expectRefused(c, "frontier_shift");
  }
  c.viewpoints.frontier_shift = 0.5;
  EXPECT_TRUE(validate(c).ok());
  c.min_member_ises = 0;
  expectRefused(c, "min_member_ises");
  c.min_member_ises = 1;
  c.max_unposed_explorations = -1;
  expectRefused(c, "max_unposed_explorations");
  c.max_unposed_explorations = 3;
  for (double f : {0.0, 1.5, std::nan("")}) {
    c.replan.replan_fraction = f;
    expectRefused(c, "replan_fraction");
  }
  c.replan.replan_fraction = 0.5;
  c.lambda_tc = -1.0;
  expectRefused(c, "lambda_tc");
  c.lambda_tc = 0.3;
  c.map_view.collision_radius = std::nan("");
  expectRefused(c, "collision_radius");
}

// A map with no surface: four no-return frames (the camera saw nothing within range) from a
// UAV at `at`, one per compass direction.
std::unique_ptr<mapping::Mapper> emptyLookAround(const Eigen::Vector3d& at, const Aabb& bounds) {
  mapping::Mapper::Config mc;
  mc.layer.voxel_size = 0.3;
  mc.layer.bounds = bounds;
  auto map = std::make_unique<mapping::Mapper>(mc);
  const int w = 752, h = 434;
  const std::vector<float> depth(static_cast<size_t>(w) * h, 0.0f);
  for (int i = 0; i < 4; ++i) {
    const double yaw = i * 1.5707963267948966;
    mapping::DepthFrame f;
    f.width = w;
    f.height = h;
    f.depth_m = depth;
    f.intrinsics.min_range = 1.0;
    f.intrinsics.max_range = 6.0;
    Eigen::Matrix3d R;  // optical frame: z forward (yaw), x right, y down
    R.col(2) = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
    R.col(1) = -Eigen::Vector3d::UnitZ();
    R.col(0) = R.col(1).cross(R.col(2));
    f.T_W_C.linear() = R;
    f.T_W_C.translation() = at;
    EXPECT_TRUE(map->integrate(f).status.ok());
  }
  return map;
}

// 60 x 60 x 6 m of bounds, a UAV asking for a plan near one corner, the map of its look around.
struct EmptySite {
  Aabb bounds;
  Eigen::Vector3d start{-25, -25, 1.5};
  std::unique_ptr<mapping::Mapper> map;
  UavPlanningInput uav;
  EmptySite() {
    bounds.min = Eigen::Vector3d(-30, -30, 0);
    bounds.max = Eigen::Vector3d(30, 30, 6);
    map = emptyLookAround(start, bounds);
    uav.id = 0;
    uav.pose.position_W = start;
    uav.needs_plan = true;
  }
};

MissionPlannerConfig exploringConfig(const Aabb& bounds) {
  MissionPlannerConfig c;
  c.map_view.collision_radius = 0.5;
  c.viewpoints.camera.min_range = 1.0;
  c.viewpoints.camera.max_range = 6.0;
  c.map_view.bounds = bounds;
  return c;
}

TEST(MissionPlannerExploration, AFleetThatSeesNoSurfaceFliesToAFrontierAndLooksAround) {
  const EmptySite site;
  const auto& [bounds, start, map_ptr, u] = site;
  const mapping::Mapper& map = *map_ptr;
  ASSERT_TRUE(map.ises().ises().empty());
  MissionPlanner planner(exploringConfig(bounds));
  std::vector<Eigen::Vector3d> targets;
  for (int round = 0; round < 3; ++round) {
    const FleetPlan plan = planner.plan(map, {u});
    ASSERT_EQ(plan.paths.size(), 1u);
    const UavPath& p = plan.paths[0];
    EXPECT_FALSE(plan.nothing_left);
    EXPECT_GT(plan.frontiers, 0u);
    ASSERT_TRUE(p.exploring);
    ASSERT_GE(p.waypoints.size(), 4u);
    // Ends with a look around on one spot: four captures a quarter turn apart.
    const auto& last = p.waypoints.back();
    for (size_t i = p.waypoints.size() - 4; i < p.waypoints.size(); ++i) {
      EXPECT_TRUE(p.waypoints[i].capture);
      EXPECT_EQ(p.waypoints[i].position_W, last.position_W);
    }
    EXPECT_TRUE(bounds.contains(last.position_W));
    EXPECT_GT((last.position_W - start).norm(), 1.0);
    for (const auto& t : targets) EXPECT_GT((t - last.position_W).norm(), 0.5);  // a new cell
    targets.push_back(last.position_W);
  }
}

TEST(MissionPlannerExploration, OffOrWithNoFrontierLeftNothingIsLeft) {
  const EmptySite site;
  const auto& [bounds, start, map_ptr, u] = site;
  const mapping::Mapper& map = *map_ptr;
  auto off = exploringConfig(bounds);
  off.explore_without_surface = false;
  MissionPlanner planner_off(off);
  const FleetPlan plan_off = planner_off.plan(map, {u});
  EXPECT_TRUE(plan_off.nothing_left);
  EXPECT_TRUE(plan_off.paths[0].waypoints.empty());
  // Exploration ends: each round takes a frontier cell not taken before, so with the map
  // unchanged (no frame came back from those flights) the cells run out and nothing is left.
  Aabb small;
  small.min = start - Eigen::Vector3d(4.0, 4.0, 1.0);
  small.max = start + Eigen::Vector3d(4.0, 4.0, 2.0);
  MissionPlanner planner_small(exploringConfig(small));
  const auto small_map = emptyLookAround(start, small);
  int rounds = 0;
  std::size_t first_frontiers = 0;
  for (; rounds < 200; ++rounds) {
    const FleetPlan p = planner_small.plan(*small_map, {u});
    if (rounds == 0) first_frontiers = p.frontiers;
    if (p.nothing_left) {  // what frontier is left (if any) has no path from the UAV
      EXPECT_FALSE(p.paths[0].exploring);
      EXPECT_LT(p.frontiers, first_frontiers);
      break;
    }
    EXPECT_TRUE(p.paths[0].exploring);
  }
  EXPECT_GT(rounds, 1);
  EXPECT_LE(static_cast<std::size_t>(rounds), first_frontiers);  // one new cell per round
}

// The memory a station checkpoints: a planner given another's memory plans as that one would.
TEST(MissionPlannerExploration, ARestoredMemoryPlansAsTheOriginalWould) {
  const EmptySite site;
  const auto& [bounds, start, map, u] = site;
  MissionPlanner original(exploringConfig(bounds));
  for (int i = 0; i < 2; ++i) ASSERT_TRUE(original.plan(*map, {u}).paths[0].exploring);
  const PlannerMemory memory = original.memory();
  EXPECT_EQ(memory.explored.size(), 2u);
  MissionPlanner restored(exploringConfig(bounds));
  restored.restoreMemory(memory);
  const FleetPlan a = original.plan(*map, {u});
  const FleetPlan b = restored.plan(*map, {u});
  ASSERT_FALSE(a.paths[0].waypoints.empty());
  ASSERT_EQ(a.paths[0].waypoints.size(), b.paths[0].waypoints.size());
  EXPECT_EQ(a.paths[0].waypoints.back().position_W, b.paths[0].waypoints.back().position_W);
  // Without the memory a fresh planner goes back to the first cell.
  MissionPlanner fresh(exploringConfig(bounds));
  EXPECT_NE(fresh.plan(*map, {u}).paths[0].waypoints.back().position_W,
            a.paths[0].waypoints.back().position_W);
}

// A wall 12 m wide and 4 m high at x = 8 m, seen by a UAV at the origin: frames facing the wall
// and a look around. The planner's δ_pose puts the wall's viewpoints in the mapped free space.
struct WallSite {
  Aabb bounds;
  Eigen::Vector3d start{0, 0, 2};
  std::unique_ptr<mapping::Mapper> map;
  UavPlanningInput uav;
  explicit WallSite(bool look_around = true) {
    bounds.min = Eigen::Vector3d(-10, -10, 0);
    bounds.max = Eigen::Vector3d(14, 10, 6);
    mapping::Mapper::Config mc;
    mc.layer.voxel_size = 0.3;
    mc.layer.bounds = bounds;
    mc.update_mesh = false;
    map = std::make_unique<mapping::Mapper>(mc);
    mapping::testing::AnalyticScene scene;
    scene.boxes.push_back({Eigen::Vector3d(8, -6, 0), Eigen::Vector3d(9, 6, 4)});
    const mapping::CameraIntrinsics k{80, 80, 80, 60, 1.0, 9.5};
    for (double yaw_deg : {-50.0, -25.0, 0.0, 25.0, 50.0, 90.0, 180.0, 270.0}) {
      if (!look_around && std::abs(yaw_deg) > 60.0) continue;
      const double a = yaw_deg * 3.14159265358979 / 180.0;
      mapping::testing::RenderedFrame f;
      const Eigen::Vector3d target = start + Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
      mapping::testing::render(scene, mapping::testing::lookAt(start, target), k, 160, 120, &f);
      EXPECT_TRUE(map->integrate(f.frame).ok());
    }
    uav.id = 7;
    uav.pose.position_W = start;
    uav.needs_plan = true;
  }
};

MissionPlannerConfig wallConfig(const Aabb& bounds) {
  MissionPlannerConfig c = exploringConfig(bounds);
  c.viewpoints.camera.max_range = 9.5;
  c.viewpoints.delta_pose = 4.0;
  return c;
}

double closestTo(const UavPath& p, const Eigen::Vector3d& start, const Eigen::Vector3d& c) {
  double best = (start - c).norm();
  Eigen::Vector3d a = start;
  for (const auto& w : p.waypoints) {
    const Eigen::Vector3d d = w.position_W - a;
    const double t =
        d.squaredNorm() > 0 ? std::clamp((c - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * d - c).norm());
    a = w.position_W;
  }
  return best;
}

TEST(MissionPlannerKeepOut, ALegThroughAKeepOutGoesAroundItAndOthersAreUnchanged) {
  const WallSite site;
  const MissionPlannerConfig c = wallConfig(site.bounds);
  const FleetPlan plain = MissionPlanner(c).plan(*site.map, {site.uav});
  ASSERT_TRUE(plain.status.ok()) << plain.status.message;
  const UavPath& p0 = plain.paths.at(0);
  ASSERT_GE(p0.waypoints.size(), 2u) << "the wall gives the UAV viewpoints to fly to";
  // A keep-out on the middle of the plan's longest leg, away from every viewpoint it flies to.
  Eigen::Vector3d a = site.start, centre = Eigen::Vector3d::Zero();
  double longest = 0.0;
  for (const auto& w : p0.waypoints) {
    if ((w.position_W - a).norm() > longest) {
      longest = (w.position_W - a).norm();
      centre = 0.5 * (a + w.position_W);
    }
    a = w.position_W;
  }
  double radius = 0.5 * longest - 0.3;
  for (const auto& w : p0.waypoints) {
    if (w.capture) radius = std::min(radius, (w.position_W - centre).norm() - 0.3);
  }
  radius = std::min(radius, (site.start - centre).norm() - 0.3);
  ASSERT_GT(radius, 0.3) << "no leg long enough to put a keep-out on";

  const std::vector<KeepOut> keep = {{3, centre, radius, false}};
  const FleetPlan routed = MissionPlanner(c).plan(*site.map, {site.uav}, keep);
  ASSERT_TRUE(routed.status.ok());
  const UavPath& p1 = routed.paths.at(0);
  ASSERT_FALSE(p1.waypoints.empty()) << "routed around, not refused";
  EXPECT_GE(closestTo(p1, site.start, centre), radius - 1e-9);
  EXPECT_LT(closestTo(p0, site.start, centre), radius);
  EXPECT_GT(p1.length_m, p0.length_m);
  EXPECT_EQ(p1.waypoints.back().position_W, p0.waypoints.back().position_W);

  // Its own keep-out does not apply to a UAV; one nowhere near its legs changes nothing.
  const std::vector<KeepOut> own = {{site.uav.id, centre, radius, false}};
  const std::vector<KeepOut> far = {{3, Eigen::Vector3d(-8, 8, 5), 2.5, true}};
  for (const auto& k : {own, far}) {
    const FleetPlan same = MissionPlanner(c).plan(*site.map, {site.uav}, k);
    ASSERT_EQ(same.paths.at(0).waypoints.size(), p0.waypoints.size());
    for (size_t i = 0; i < p0.waypoints.size(); ++i)
      EXPECT_EQ(same.paths[0].waypoints[i].position_W, p0.waypoints[i].position_W);
  }
}

TEST(MissionPlannerKeepOut, APoseInsideAKeepOutIsSkippedAndAUavInsideOneMayOnlyLeave) {
  const WallSite site;
  const MissionPlannerConfig c = wallConfig(site.bounds);
  const FleetPlan plain = MissionPlanner(c).plan(*site.map, {site.uav});
  const UavPath& p0 = plain.paths.at(0);
  ASSERT_FALSE(p0.waypoints.empty());
  const Eigen::Vector3d first_pose = p0.waypoints.back().position_W;
  // A lost UAV hovering on a viewpoint: the plan flies to none within 1 m of it.
  const std::vector<KeepOut> lost = {{3, first_pose, 1.0, true}};
  const FleetPlan skipped = MissionPlanner(c).plan(*site.map, {site.uav}, lost);
  for (const auto& w : skipped.paths.at(0).waypoints) {
    if (w.capture) {
      EXPECT_GE((w.position_W - first_pose).norm(), 1.0);
    }
  }

  // A keep-out the UAV starts inside of, 1 m away: the plan never comes nearer than that.
  const Eigen::Vector3d beside = site.start + Eigen::Vector3d(0.0, 1.0, 0.0);
  const std::vector<KeepOut> near = {{3, beside, 2.5, true}};
  const FleetPlan leaving = MissionPlanner(c).plan(*site.map, {site.uav}, near);
  ASSERT_TRUE(leaving.status.ok());
  ASSERT_FALSE(leaving.paths.at(0).waypoints.empty()) << "it may move away";
  EXPECT_GE(closestTo(leaving.paths[0], site.start, beside), 0.9);

  const std::vector<KeepOut> bad = {{3, Eigen::Vector3d(std::nan(""), 0, 0), 1.0, false}};
  const FleetPlan refused = MissionPlanner(c).plan(*site.map, {site.uav}, bad);
  EXPECT_FALSE(refused.status.ok());
  EXPECT_NE(refused.status.message.find("keep_out"), std::string::npos);
}

// The wall seen only ahead, and a δ_pose that puts its viewpoints behind the UAV (x = -1), in
// space never seen: its ISEs have no pose in the mapped free space. Frontiers near them are
// explored (a bounded number of times) before nothing is left.
TEST(MissionPlannerExploration, IsesWithoutAPoseAreExploredForBeforeTheMissionEnds) {
  const WallSite site(/*look_around=*/false);
  MissionPlannerConfig c = wallConfig(site.bounds);
  c.viewpoints.delta_pose = 9.0;
  c.viewpoints.distance_factors.clear();  // the nominal pose only
  c.viewpoints.tilt_angles_deg.clear();
  c.max_unposed_explorations = 2;
  MissionPlanner planner(c);
  int explored = 0;
  FleetPlan p;
  for (int round = 0; round < 6; ++round) {
    p = planner.plan(*site.map, {site.uav});
    ASSERT_TRUE(p.status.ok());
    ASSERT_TRUE(p.paths.at(0).clusters.empty()) << "the wall's ISEs have poses here";
    ASSERT_GT(p.ises_no_pose, 0u);
    if (!p.paths[0].exploring) break;
    ++explored;
    EXPECT_FALSE(p.nothing_left);
  }
  EXPECT_EQ(explored, 2);  // the map did not change: the budget ends it
  EXPECT_TRUE(p.nothing_left);

  c.max_unposed_explorations = 0;  // the paper's rule: no pose anywhere is the end
  const FleetPlan off = MissionPlanner(c).plan(*site.map, {site.uav});
  EXPECT_TRUE(off.nothing_left);
  EXPECT_TRUE(off.paths.at(0).waypoints.empty());
}

}  // namespace
}  // namespace gs::planner
