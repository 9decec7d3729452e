#include "gs/planner/roadmap/roadmap.h"

#include "planner_test_maps.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gs::planner {
namespace {

using test::GridMap;

// 20 x 12 x 4 m, two walls forcing a zig-zag: a gap at high y in the first, at low y in the second.
GridMap makeZigZag() {
  GridMap map(Eigen::Vector3d(0, 0, 0), Eigen::Vector3i(80, 48, 16), 0.25, 0.5);
  map.setBox({9.6, -1, -1}, {10.4, 8.0, 5}, GridMap::kOccupied);
  map.setBox({14.6, 4.0, -1}, {15.4, 13, 5}, GridMap::kOccupied);
  return map;
}

Roadmap::Config configFor(const PlannerMap& map) {
  Roadmap::Config c;
  c.bounds = map.bounds();
  c.milestone_density = 0.6;
  c.seed = 7;
  return c;
}

TEST(Roadmap, PathsAreCollisionFreeAndNearGridOptimal) {
  GridMap map = makeZigZag();
  Roadmap roadmap(&map, configFor(map));
  ASSERT_TRUE(roadmap.status().ok()) << roadmap.status().message;
  EXPECT_GT(roadmap.grow(), 0u);
  const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> queries = {
      {{2, 2, 2}, {18, 10, 2}}, {{2, 10, 1.5}, {18, 2, 2.5}}, {{5, 6, 2}, {12, 2, 2}}};
  for (const auto& [a, b] : queries) {
    roadmap.clearQueries();
    QueryId qa = 0, qb = 0;
    ASSERT_TRUE(roadmap.addQuery(a, &qa).ok());
    ASSERT_TRUE(roadmap.addQuery(b, &qb).ok());
    RoadmapPath path;
    const Status s = roadmap.findPath(qa, qb, {}, &path);
    ASSERT_TRUE(s.ok()) << s.message;
    EXPECT_TRUE(path.waypoints_W.front().isApprox(a));
    EXPECT_TRUE(path.waypoints_W.back().isApprox(b));
    EXPECT_TRUE(test::polylineFree(map, path.waypoints_W, 0.02));
    const double reference = test::gridAStar(map, a, b);
    ASSERT_TRUE(std::isfinite(reference));
    EXPECT_LE(path.length, 1.2 * reference) << "A* " << reference;
    EXPECT_LE(path.length, path.graph_length + 1e-9);
    // The path must really go around the walls: longer than the straight line.
    if (a.x() < 9 && b.x() > 16) {
      EXPECT_GT(path.length, (b - a).norm() + 1.0);
    }
  }
}

// A map of which only a box has been observed (Roadmap::Config::sample_observed_only).
class PartlyObserved final : public PlannerMap {
 public:
  explicit PartlyObserved(const PlannerMap* map) : map_(map) {}
  Aabb observed;
  bool isPoseFree(const Eigen::Vector3d& p) const override { return map_->isPoseFree(p); }
  double motionResolution() const override { return map_->motionResolution(); }
  bool isLineOfSightClear(const Eigen::Vector3d& from,
                          const mapping::GlobalVoxelIndex& target) const override {
    return map_->isLineOfSightClear(from, target);
  }
  const Aabb& bounds() const override { return map_->bounds(); }
  double voxelSize() const override { return map_->voxelSize(); }
  Aabb observedBounds() const override { return observed; }

 private:
  const PlannerMap* map_;
};

double volume(const Aabb& b) { return (b.max - b.min).prod(); }

TEST(Roadmap, SamplesOnlyWhatTheMapObservedAndKeepsTheDensityAsThatGrows) {
  GridMap grid = makeZigZag();  // 20 x 12 x 4 m
  PartlyObserved map(&grid);
  map.observed.min = Eigen::Vector3d(2, 2, 0);
  map.observed.max = Eigen::Vector3d(6, 6, 2);
  Roadmap::Config c = configFor(map);
  c.sample_margin = 1.0;
  Roadmap roadmap(&map, c);
  roadmap.grow();
  // The observed box grown by the margin, clipped to the bounds: 6 x 6 x 3 m.
  const double first = c.milestone_density * 6 * 6 * 3;
  EXPECT_NEAR(static_cast<double>(roadmap.stats().milestones), first, 1.0);
  // A query 10 m from that region has no milestone within reach of it.
  QueryId far = 0, near = 0;
  ASSERT_TRUE(roadmap.addQuery({18, 10, 2}, &far).ok());
  ASSERT_TRUE(roadmap.addQuery({4, 4, 1}, &near).ok());
  const QueryId src[1] = {near};
  EXPECT_FALSE(std::isfinite(roadmap.search(src).query_distance[far]));
  // The map has now seen everything: the rest of the bounds gets its share, no more.
  map.observed = map.bounds();
  roadmap.grow();
  EXPECT_NEAR(static_cast<double>(roadmap.stats().milestones),
              c.milestone_density * volume(map.bounds()), 1.0);
  roadmap.clearQueries();
  ASSERT_TRUE(roadmap.addQuery({18, 10, 2}, &far).ok());
  ASSERT_TRUE(roadmap.addQuery({4, 4, 1}, &near).ok());
  const QueryId src2[1] = {near};
  EXPECT_TRUE(std::isfinite(roadmap.search(src2).query_distance[far]));
}

TEST(Roadmap, SearchDistancesMatchPathsAndRespectBound) {
  GridMap map = makeZigZag();
  Roadmap roadmap(&map, configFor(map));
  roadmap.grow();
  QueryId q0 = 0, q1 = 0, q2 = 0;
  ASSERT_TRUE(roadmap.addQuery({2, 2, 2}, &q0).ok());
  ASSERT_TRUE(roadmap.addQuery({3, 2, 2}, &q1).ok());
  ASSERT_TRUE(roadmap.addQuery({18, 10, 2}, &q2).ok());
  const std::vector<QueryId> src = {q0};
  const SearchResult all = roadmap.search(src);
  EXPECT_DOUBLE_EQ(all.query_distance[q0], 0.0);
  EXPECT_NEAR(all.query_distance[q1], 1.0, 1e-9);  // direct query-query edge
  RoadmapPath path;
  ASSERT_TRUE(roadmap.findPath(q0, q2, {}, &path).ok());
  EXPECT_NEAR(all.query_distance[q2], path.graph_length, 1e-9);
  const SearchResult bounded = roadmap.search(src, 5.0);
  EXPECT_NEAR(bounded.query_distance[q1], 1.0, 1e-9);
  EXPECT_EQ(bounded.query_distance[q2], kUnreachable);
  // Multi-source: the far query is reached from whichever source is closer.
  const std::vector<QueryId> both = {q0, q2};
  const SearchResult multi = roadmap.search(both);
  EXPECT_EQ(multi.query_origin[q1], q0);
  EXPECT_DOUBLE_EQ(multi.query_distance[q2], 0.0);
}

TEST(Roadmap, AGroupedSearchGivesEachGroupsNearestTargetAsAFullSearchDoesAndStopsEarlier) {
  GridMap map = makeZigZag();
  Roadmap roadmap(&map, configFor(map));
  roadmap.grow();
  // Queries on a 5 x 3 lattice across the zig-zag, in groups of three by x.
  std::vector<QueryId> targets;
  std::vector<std::uint32_t> group;
  const double xs[5] = {1.5, 5.0, 8.0, 12.5, 18.0};  // clear of the walls at x = 10 and 15
  for (int i = 0; i < 15; ++i) {
    QueryId q = 0;
    const Eigen::Vector3d p(xs[i / 3], 2.0 + 4.0 * (i % 3), 2.0);
    ASSERT_TRUE(roadmap.addQuery(p, &q).ok()) << p.transpose();
    targets.push_back(q);
    group.push_back(static_cast<std::uint32_t>(i / 3));
  }
  for (QueryId source : {targets[0], targets[7], targets[14]}) {
    const std::vector<QueryId> src = {source};
    const SearchResult full = roadmap.search(src);
    const SearchResult near = roadmap.searchNearestOfGroups(src, targets, group);
    std::size_t missing = 0;
    for (std::uint32_t g = 0; g < 5; ++g) {
      double best_full = kUnreachable, best_near = kUnreachable;
      for (std::size_t i = 0; i < targets.size(); ++i) {
        if (group[i] != g) continue;
        best_full = std::min(best_full, full.query_distance[targets[i]]);
        best_near = std::min(best_near, near.query_distance[targets[i]]);
      }
      ASSERT_TRUE(std::isfinite(best_full));
      EXPECT_EQ(best_near, best_full) << "group " << g;  // exactly, not nearly
      for (std::size_t i = 0; i < targets.size(); ++i) {
        const QueryId t = targets[i];
        if (group[i] != g) continue;
        if (full.query_distance[t] == best_full) {
          EXPECT_EQ(near.query_distance[t], best_full);  // every nearest one, ties too
          EXPECT_EQ(near.query_origin[t], full.query_origin[t]);
        } else if (near.query_distance[t] == kUnreachable) {
          ++missing;
        } else {
          EXPECT_EQ(near.query_distance[t], full.query_distance[t]);
        }
      }
    }
    EXPECT_GT(missing, 0u) << "the grouped search went on past the last group's nearest target";
  }
  // Mismatched spans: nothing is reached.
  const std::vector<QueryId> src = {targets[0]};
  const SearchResult bad = roadmap.searchNearestOfGroups(src, targets, {});
  EXPECT_EQ(bad.query_distance[targets[0]], kUnreachable);
}

TEST(Roadmap, DeterministicForASeed) {
  GridMap map = makeZigZag();
  std::vector<std::vector<Eigen::Vector3d>> runs;
  for (int run = 0; run < 2; ++run) {
    Roadmap roadmap(&map, configFor(map));
    roadmap.grow();
    QueryId a = 0, b = 0;
    ASSERT_TRUE(roadmap.addQuery({2, 2, 2}, &a).ok());
    ASSERT_TRUE(roadmap.addQuery({18, 10, 2}, &b).ok());
    RoadmapPath path;
    ASSERT_TRUE(roadmap.findPath(a, b, {}, &path).ok());
    runs.push_back(path.waypoints_W);
  }
  ASSERT_EQ(runs[0].size(), runs[1].size());
  for (std::size_t i = 0; i < runs[0].size(); ++i) EXPECT_EQ(runs[0][i], runs[1][i]);
}

TEST(Roadmap, MapChangeRevalidatesOnlyTouchedEdges) {
  GridMap map = makeZigZag();
  Roadmap roadmap(&map, configFor(map));
  roadmap.grow();
  QueryId a = 0, b = 0;
  ASSERT_TRUE(roadmap.addQuery({2, 10, 2}, &a).ok());
  ASSERT_TRUE(roadmap.addQuery({8, 10, 2}, &b).ok());
  RoadmapPath before;
  ASSERT_TRUE(roadmap.findPath(a, b, {}, &before).ok());
  EXPECT_NEAR(before.length, 6.0, 1e-9);  // straight line
  const std::vector<QueryId> src = {a};
  roadmap.search(src);  // validates edges over the whole reachable map
  const std::size_t validated = roadmap.stats().validated_edges;
  EXPECT_GT(validated, 0u);

  // A pillar appears between the two queries; report the blocks it touches (block side 2 m).
  map.setBox({4.6, 9.0, -1}, {5.4, 11.0, 5}, GridMap::kOccupied);
  std::vector<mapping::BlockIndex> changed = {{2, 4, 0}, {2, 5, 0}, {2, 4, 1}, {2, 5, 1}};
  roadmap.invalidate(changed, 2.0);
  const RoadmapStats s = roadmap.stats();
  EXPECT_GT(s.invalidated_edges, 0u);
  EXPECT_LT(s.invalidated_edges, validated);  // only the edges near the change
  RoadmapPath after;
  ASSERT_TRUE(roadmap.findPath(a, b, {}, &after).ok());
  EXPECT_TRUE(test::polylineFree(map, after.waypoints_W, 0.02));
  EXPECT_GT(after.length, before.length + 0.3);
}

TEST(Roadmap, UnknownSpaceOpensUpAfterInvalidation) {
  GridMap map = makeZigZag();
  map.setBox({9.6, 7.9, -1}, {10.4, 13, 5}, GridMap::kUnknown);  // first gap not yet seen
  Roadmap roadmap(&map, configFor(map));
  roadmap.grow();
  QueryId a = 0, b = 0;
  ASSERT_TRUE(roadmap.addQuery({2, 2, 2}, &a).ok());
  ASSERT_TRUE(roadmap.addQuery({18, 10, 2}, &b).ok());
  RoadmapPath path;
  EXPECT_EQ(roadmap.findPath(a, b, {}, &path).code, ErrorCode::kBadPose);
  map.setBox({9.6, 8.1, -1}, {10.4, 13, 5}, GridMap::kFree);
  roadmap.invalidateAll();
  EXPECT_TRUE(roadmap.findPath(a, b, {}, &path).ok());
}

TEST(Roadmap, OtherUavsAreObstacles) {
  GridMap map = makeZigZag();
  Roadmap roadmap(&map, configFor(map));
  roadmap.grow();
  QueryId a = 0, b = 0;
  ASSERT_TRUE(roadmap.addQuery({2, 10, 2}, &a).ok());
  ASSERT_TRUE(roadmap.addQuery({8, 10, 2}, &b).ok());
  const std::vector<SphereObstacle> uav = {{Eigen::Vector3d(5, 10, 2), 1.0}};
  RoadmapPath path;
  ASSERT_TRUE(roadmap.findPath(a, b, uav, &path).ok());
  for (std::size_t i = 0; i + 1 < path.waypoints_W.size(); ++i) {
    for (int k = 0; k <= 100; ++k) {
      const Eigen::Vector3d p =
          path.waypoints_W[i] + (path.waypoints_W[i + 1] - path.waypoints_W[i]) * (k / 100.0);
      EXPECT_GE((p - uav[0].center_W).norm(), 1.0 - 1e-9);
    }
  }
  // A UAV parked in the only gap of the first wall cuts the map in two.
  roadmap.clearQueries();
  ASSERT_TRUE(roadmap.addQuery({2, 2, 2}, &a).ok());
  ASSERT_TRUE(roadmap.addQuery({18, 10, 2}, &b).ok());
  const std::vector<SphereObstacle> plug = {{Eigen::Vector3d(10, 10, 2), 3.0}};
  EXPECT_EQ(roadmap.findPath(a, b, plug, &path).code, ErrorCode::kBadPose);
}

TEST(Roadmap, InvalidInputsGiveErrors) {
  GridMap map = makeZigZag();
  Roadmap::Config bad = configFor(map);
  bad.bounds = Aabb();  // infinite
  EXPECT_FALSE(Roadmap(&map, bad).status().ok());
  EXPECT_FALSE(Roadmap(nullptr, configFor(map)).status().ok());

  Roadmap roadmap(&map, configFor(map));
  roadmap.grow();
  QueryId q = 0;
  const double nan = std::nan("");
  EXPECT_EQ(roadmap.addQuery({nan, 1, 1}, &q).code, ErrorCode::kBadArgument);
  EXPECT_EQ(roadmap.addQuery({-5, 1, 1}, &q).code, ErrorCode::kBadArgument);
  EXPECT_EQ(roadmap.addQuery({10, 2, 2}, &q).code, ErrorCode::kBadPose);  // inside the wall
  EXPECT_EQ(roadmap.numQueries(), 0u);
  RoadmapPath path;
  EXPECT_EQ(roadmap.findPath(0, 1, {}, &path).code, ErrorCode::kBadArgument);
  EXPECT_TRUE(roadmap.search({}).query_distance.empty());
}

}  // namespace
}  // namespace gs::planner
