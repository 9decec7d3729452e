#include "gs/planner/round.h"

#include "planner_test_layers.h"
#include "planner_test_maps.h"

#include <gtest/gtest.h>

#include <set>

namespace gs::planner {
namespace {

using mapping::VoxelState;
constexpr double kVoxel = 0.3;

// Two half-scanned walls (checkerboard patches of occupied/unknown voxels) facing each other
// across a free hall, unknown behind them, ground below.
VoxelState hall(const Eigen::Vector3d& c) {
  auto patchy = [&](bool in_patch) {
    const int iy = static_cast<int>(std::floor(c.y() / kVoxel));
    const int iz = static_cast<int>(std::floor(c.z() / kVoxel));
    return in_patch && ((iy + iz) % 2 == 0) ? VoxelState::kUnknown : VoxelState::kOccupied;
  };
  const bool patch_rows = c.z() > 1.5 && c.z() < 5.0;
  if (c.x() >= 14.6 || c.x() < -0.6) return VoxelState::kUnknown;
  if (c.x() >= 14.0)
    return c.x() < 14.3 ? patchy(patch_rows && c.y() > 2 && c.y() < 10) : VoxelState::kOccupied;
  if (c.x() < 0.0)
    return c.x() >= -0.3 ? patchy(patch_rows && c.y() > 4 && c.y() < 16) : VoxelState::kOccupied;
  if (c.z() < 0.0) return VoxelState::kOccupied;
  return VoxelState::kEmpty;
}

test::TestWorld makeHall() {
  return test::makeWorld(kVoxel, test::box({-1, 0, 0}, {15, 18, 7}), {-4, -2, -2}, {50, 62, 25},
                         hall);
}

RoundConfig configFor(const test::TestWorld& w) {
  RoundConfig c;
  c.roadmap.bounds = w.view->bounds();
  c.roadmap.milestone_density = 0.1;
  c.roadmap.seed = 3;
  return c;
}

const std::vector<UavState> kUavs = {{1, Eigen::Vector3d(7, 3, 2), 0.0, 1.0},
                                     {2, Eigen::Vector3d(7, 15, 2), 0.0, 1.0}};

TEST(Round, FullRoundIsConsistent) {
  const test::TestWorld w = makeHall();
  ASSERT_GT(w.ises.size(), 50u);
  RoundPlanner planner(w.view.get(), configFor(w));
  ASSERT_TRUE(planner.status().ok()) << planner.status().message;
  const RoundResult r = planner.run(w.ises, kUavs);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.num_ises, w.ises.size());
  ASSERT_FALSE(r.viewpoints.empty());
  ASSERT_FALSE(r.clusters.empty());
  EXPECT_LT(r.viewpoints.size(), w.ises.size());  // aggregation merged some
  EXPECT_EQ(r.visible.size(), r.viewpoints.size());
  EXPECT_EQ(r.viewpoint_query.size(), r.viewpoints.size());
  EXPECT_EQ(r.uav_query.size(), kUavs.size());

  // Every ISE is accounted for: C_rem, or the source of exactly one viewpoint.
  std::vector<int> sources(w.ises.size(), 0);
  for (const Viewpoint& v : r.viewpoints)
    for (std::uint32_t i : v.source_ises) ++sources[i];
  for (std::uint32_t i : r.unreachable_ises) ++sources[i];
  for (int s : sources) EXPECT_EQ(s, 1);

  // Both walls get clusters; clusters partition the reached viewpoints.
  std::set<std::uint32_t> clustered;
  bool west = false, east = false;
  for (std::size_t c = 0; c < r.clusters.size(); ++c) {
    const Cluster& cl = r.clusters[c];
    ASSERT_FALSE(cl.viewpoints.empty());
    std::vector<std::uint32_t> u;
    for (std::uint32_t vp : cl.viewpoints) {
      EXPECT_TRUE(clustered.insert(vp).second);
      EXPECT_EQ(r.viewpoint_cluster[vp], static_cast<int>(c));
      u.insert(u.end(), r.visible[vp].begin(), r.visible[vp].end());
      west = west || w.ises[r.viewpoints[vp].source_ises[0]].position_W.x() < 1;
      east = east || w.ises[r.viewpoints[vp].source_ises[0]].position_W.x() > 13;
    }
    std::sort(u.begin(), u.end());
    u.erase(std::unique(u.begin(), u.end()), u.end());
    EXPECT_EQ(cl.covered, u);
    EXPECT_DOUBLE_EQ(cl.gain, double(u.size()) / w.ises.size());
    EXPECT_GT(cl.gain, 0.0);
    const std::size_t m = cl.viewpoints.size();
    ASSERT_EQ(cl.member_distance.size(), m * m);
    for (std::size_t i = 0; i < m; ++i) {
      EXPECT_EQ(cl.member_distance[i * m + i], 0.0);
      for (std::size_t j = 0; j < m; ++j) {
        EXPECT_NEAR(cl.member_distance[i * m + j], cl.member_distance[j * m + i], 1e-9);
        EXPECT_GE(cl.member_distance[i * m + j] + 1e-9,
                  (r.viewpoints[cl.viewpoints[i]].pose.position_W -
                   r.viewpoints[cl.viewpoints[j]].pose.position_W)
                      .norm());
      }
    }
  }
  EXPECT_TRUE(west && east);
  EXPECT_EQ(clustered.size() + r.unreached_viewpoints.size(), r.viewpoints.size());

  // Links: symmetric (undirected roadmap), exit/entry poses belong to the right clusters, and
  // the link is no shorter than the straight line between them.
  const std::size_t nc = r.clusters.size();
  ASSERT_EQ(r.cluster_links.size(), nc * nc);
  for (std::size_t a = 0; a < nc; ++a)
    for (std::size_t b = 0; b < nc; ++b) {
      const ClusterLink& l = r.link(a, b);
      if (a == b) {
        EXPECT_EQ(l.distance, 0.0);
        continue;
      }
      EXPECT_NEAR(l.distance, r.link(b, a).distance, 1e-9);
      EXPECT_EQ(r.viewpoint_cluster[l.exit_viewpoint], static_cast<int>(a));
      EXPECT_EQ(r.viewpoint_cluster[l.entry_viewpoint], static_cast<int>(b));
      EXPECT_GE(l.distance + 1e-9, (r.viewpoints[l.exit_viewpoint].pose.position_W -
                                    r.viewpoints[l.entry_viewpoint].pose.position_W)
                                       .norm());
    }
  ASSERT_EQ(r.uav_cluster_links.size(), kUavs.size());
  EXPECT_TRUE(std::isfinite(r.uav_cluster_links[0][0].distance));
}

TEST(Round, ClusterLinksAreThoseOfFullSearchesFromEveryCluster) {
  const test::TestWorld w = makeHall();
  RoundPlanner planner(w.view.get(), configFor(w));
  const RoundResult r = planner.run(w.ises, kUavs);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const std::size_t nc = r.clusters.size();
  ASSERT_GT(nc, 3u);
  // The reference: a search from all of a cluster's poses over the whole roadmap; a link is the
  // nearest pose of the other cluster, the first in its order among equals.
  for (std::size_t a = 0; a < nc; ++a) {
    std::vector<QueryId> src;
    for (std::uint32_t vp : r.clusters[a].viewpoints) src.push_back(r.viewpoint_query[vp]);
    const SearchResult full = planner.roadmap().search(src);
    for (std::size_t b = 0; b < nc; ++b) {
      if (a == b) continue;
      ClusterLink want;
      for (std::uint32_t vp : r.clusters[b].viewpoints) {
        const double d = full.query_distance[r.viewpoint_query[vp]];
        if (d < want.distance) {
          want.distance = d;
          want.entry_viewpoint = vp;
          for (std::uint32_t e : r.clusters[a].viewpoints)
            if (r.viewpoint_query[e] == full.query_origin[r.viewpoint_query[vp]])
              want.exit_viewpoint = e;
        }
      }
      const ClusterLink& got = r.link(a, b);
      EXPECT_EQ(got.distance, want.distance) << a << " -> " << b;
      EXPECT_EQ(got.entry_viewpoint, want.entry_viewpoint) << a << " -> " << b;
      EXPECT_EQ(got.exit_viewpoint, want.exit_viewpoint) << a << " -> " << b;
    }
  }
}

TEST(Round, PathsToViewpointsAreCollisionFreeAndAvoidOtherUavs) {
  const test::TestWorld w = makeHall();
  RoundPlanner planner(w.view.get(), configFor(w));
  const RoundResult r = planner.run(w.ises, kUavs);
  ASSERT_TRUE(r.status.ok());
  int checked = 0;
  for (std::size_t c = 0; c < r.clusters.size() && checked < 6; ++c, ++checked) {
    const std::uint32_t vp = r.uav_cluster_links[0][c].entry_viewpoint;
    RoadmapPath path;
    const Status s = planner.pathToViewpoint(r, kUavs, 0, vp, &path);
    ASSERT_TRUE(s.ok()) << s.message;
    EXPECT_TRUE(path.waypoints_W.front().isApprox(kUavs[0].position_W));
    EXPECT_TRUE(path.waypoints_W.back().isApprox(r.viewpoints[vp].pose.position_W));
    EXPECT_LE(path.length, r.uav_distance[0][vp] + 1e-9);
    for (std::size_t i = 0; i + 1 < path.waypoints_W.size(); ++i) {
      const Eigen::Vector3d a = path.waypoints_W[i], b = path.waypoints_W[i + 1];
      for (int k = 0; k <= 200; ++k) {
        const Eigen::Vector3d p = a + (b - a) * (k / 200.0);
        EXPECT_GE((p - kUavs[1].position_W).norm(), 2.0 - 1e-6);
        // The UAV's own start sphere is exempt (it is there); elsewhere the map must be free.
        if ((p - kUavs[0].position_W).norm() > 1.0) {
          EXPECT_TRUE(w.sphereEmpty(p, 1.0)) << p.transpose();
        }
      }
    }
  }
  EXPECT_GT(checked, 0);
  RoadmapPath path;
  EXPECT_FALSE(planner.pathToViewpoint(r, kUavs, 5, 0, &path).ok());
  EXPECT_FALSE(planner.pathToViewpoint(r, kUavs, 0, 1u << 30, &path).ok());
}

TEST(Round, DeterministicAndRepeatable) {
  const test::TestWorld w = makeHall();
  RoundPlanner a(w.view.get(), configFor(w));
  RoundPlanner b(w.view.get(), configFor(w));
  const RoundResult ra = a.run(w.ises, kUavs);
  const RoundResult rb = b.run(w.ises, kUavs);
  ASSERT_TRUE(ra.status.ok() && rb.status.ok());
  ASSERT_EQ(ra.clusters.size(), rb.clusters.size());
  for (std::size_t c = 0; c < ra.clusters.size(); ++c) {
    EXPECT_EQ(ra.clusters[c].viewpoints, rb.clusters[c].viewpoints);
    EXPECT_EQ(ra.clusters[c].member_distance, rb.clusters[c].member_distance);
  }
  for (std::size_t i = 0; i < ra.cluster_links.size(); ++i)
    EXPECT_EQ(ra.cluster_links[i].distance, rb.cluster_links[i].distance);
  // A second round on the same planner (roadmap kept, map reported unchanged) agrees on the
  // viewpoints and clusters.
  a.mapChanged({}, 2.4);
  const RoundResult again = a.run(w.ises, kUavs);
  ASSERT_TRUE(again.status.ok());
  EXPECT_EQ(again.viewpoints.size(), ra.viewpoints.size());
  EXPECT_EQ(again.clusters.size(), ra.clusters.size());
}

TEST(Round, InvalidInputsGiveClearErrorsOrEmptyResults) {
  const test::TestWorld w = makeHall();
  RoundPlanner planner(w.view.get(), configFor(w));
  const RoundResult empty = planner.run({}, kUavs);
  EXPECT_TRUE(empty.status.ok());
  EXPECT_TRUE(empty.viewpoints.empty());
  EXPECT_TRUE(empty.clusters.empty());
  EXPECT_EQ(empty.num_ises, 0u);

  EXPECT_EQ(planner.run(w.ises, {}).status.code, ErrorCode::kBadArgument);
  std::vector<UavState> outside = {{1, Eigen::Vector3d(50, 3, 2), 0.0, 1.0}};
  const RoundResult ro = planner.run(w.ises, outside);
  EXPECT_EQ(ro.status.code, ErrorCode::kBadArgument);
  EXPECT_NE(ro.status.message.find("outside"), std::string::npos) << ro.status.message;
  EXPECT_TRUE(ro.clusters.empty());
  std::vector<UavState> nan = {{1, Eigen::Vector3d(std::nan(""), 3, 2), 0.0, 1.0}};
  EXPECT_EQ(planner.run(w.ises, nan).status.code, ErrorCode::kBadArgument);
  std::vector<UavState> dup = {kUavs[0], kUavs[0]};
  EXPECT_EQ(planner.run(w.ises, dup).status.code, ErrorCode::kBadArgument);

  std::vector<IseInput> nan_ises = w.ises;
  nan_ises[0].position_W.x() = std::nan("");
  nan_ises[1].n_v = Eigen::Vector3d::Zero();
  const RoundResult rn = planner.run(nan_ises, kUavs);
  ASSERT_TRUE(rn.status.ok());
  EXPECT_NE(std::find(rn.unreachable_ises.begin(), rn.unreachable_ises.end(), 0u),
            rn.unreachable_ises.end());
  EXPECT_NE(std::find(rn.unreachable_ises.begin(), rn.unreachable_ises.end(), 1u),
            rn.unreachable_ises.end());

  RoundConfig bad = configFor(w);
  bad.roadmap.bounds = Aabb();
  RoundPlanner broken(w.view.get(), bad);
  EXPECT_FALSE(broken.status().ok());
  EXPECT_FALSE(broken.run(w.ises, kUavs).status.ok());
  EXPECT_FALSE(RoundPlanner(nullptr, configFor(w)).status().ok());
}

}  // namespace
}  // namespace gs::planner
