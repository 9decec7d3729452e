#include "gs/planner/clustering/clustering.h"

#include "planner_test_layers.h"

#include <gtest/gtest.h>

namespace gs::planner {
namespace {

using mapping::VoxelState;

// Known free box 12 x 10 x 4 m with a thin wall x ∈ [4.8, 5.2], y < 7 (open at y > 7).
VoxelState scene(const Eigen::Vector3d& c) {
  if (c.x() > 4.8 && c.x() < 5.2 && c.y() < 7.0) return VoxelState::kOccupied;
  return VoxelState::kEmpty;
}

struct Fixture {
  test::TestWorld world = test::makeWorld(0.2, test::box({0, 0, 0}, {12, 10, 4}), {-5, -5, -5},
                                          {65, 55, 25}, scene, /*radius=*/0.3, /*min_alt=*/0.3);
  std::unique_ptr<Roadmap> roadmap;
  std::vector<QueryId> queries;

  explicit Fixture(const std::vector<Eigen::Vector3d>& poses) {
    Roadmap::Config rc;
    rc.bounds = world.view->bounds();
    rc.milestone_density = 1.0;
    roadmap = std::make_unique<Roadmap>(world.view.get(), rc);
    roadmap->grow();
    roadmap->densify(poses);
    for (const auto& p : poses) {
      QueryId q = 0;
      EXPECT_TRUE(roadmap->addQuery(p, &q).ok()) << p.transpose();
      queries.push_back(q);
    }
  }
};

TEST(Clustering, PathDistanceNotEuclideanDecides) {
  const std::vector<Eigen::Vector3d> poses = {
      // Voxel centres (0.2 m voxels), so the clearance is not eaten by the corner offset.
      {4.5, 3.1, 2.1},   // 0: west of the wall
      {5.5, 3.1, 2.1},   // 1: 1 m from pose 0, east of the wall
      {3.5, 3.1, 2.1},   // 2: 1 m from pose 0, same side  -> with 0
      {6.5, 3.1, 2.1},   // 3: 1 m from pose 1, same side  -> with 1
      {6.5, 6.5, 2.1},   // 4: 3.4 m from pose 3: isolated at d_v, joins 1/3 by growth
      {11.1, 8.9, 2.1},  // 5: far from all -> alone
  };
  Fixture f(poses);
  ClusteringConfig config;  // d_v 2, d_v_max 5
  const PoseNeighbourhood hood = poseNeighbourhood(*f.roadmap, f.queries, config.d_v_max);
  ASSERT_EQ(hood.size(), poses.size());
  // The two poses across the wall are not within d_v_max of each other on the roadmap.
  for (const PoseNeighbour& n : hood[0]) EXPECT_NE(n.pose, 1u) << n.distance;
  const ClusteringResult r = clusterPoses(hood, config);
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(r.cluster_of[0], r.cluster_of[2]);
  EXPECT_EQ(r.cluster_of[1], r.cluster_of[3]);
  EXPECT_NE(r.cluster_of[0], r.cluster_of[1]);
  EXPECT_EQ(r.cluster_of[4], r.cluster_of[3]);
  EXPECT_EQ(r.grown, 1u);
  EXPECT_EQ(r.clusters.size(), 3u);
  EXPECT_EQ(r.clusters[r.cluster_of[5]], (std::vector<std::uint32_t>{5}));
  // Ordered by smallest member, members sorted.
  EXPECT_EQ(r.clusters[0], (std::vector<std::uint32_t>{0, 2}));
  EXPECT_EQ(r.clusters[1], (std::vector<std::uint32_t>{1, 3, 4}));
}

TEST(Clustering, SingleLinkageChains) {
  // Hand-made neighbourhood: 0-1 and 1-2 below d_v, 0-2 above: one cluster.
  PoseNeighbourhood hood(4);
  hood[0] = {{1, 1.5}, {2, 3.0}};
  hood[1] = {{0, 1.5}, {2, 1.5}};
  hood[2] = {{1, 1.5}, {0, 3.0}};
  ClusteringConfig config;
  config.mode = ClusteringConfig::Mode::kSingleLinkage;
  const ClusteringResult r = clusterPoses(hood, config);
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(r.clusters.size(), 2u);
  EXPECT_EQ(r.clusters[0], (std::vector<std::uint32_t>{0, 1, 2}));
  EXPECT_EQ(r.clusters[1], (std::vector<std::uint32_t>{3}));
}

TEST(Clustering, InvalidConfigAndEmptyInput) {
  ClusteringConfig bad;
  bad.d_v_max = 1.0;  // below d_v
  EXPECT_FALSE(clusterPoses(PoseNeighbourhood(2), bad).status.ok());
  bad = ClusteringConfig();
  bad.d_v = std::nan("");
  EXPECT_FALSE(validate(bad).ok());
  const ClusteringResult empty = clusterPoses({}, ClusteringConfig());
  EXPECT_TRUE(empty.status.ok());
  EXPECT_TRUE(empty.clusters.empty());
}

}  // namespace
}  // namespace gs::planner

namespace gs::planner {
namespace {

// Seven poses on a line, 1.5 m apart: single linkage chains them all; seeded clusters stay
// within d_v of their seed, and the highest-priority pose seeds first.
PoseNeighbourhood line(int n, double spacing) {
  PoseNeighbourhood hood(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double d = std::abs(i - j) * spacing;
      if (i != j && d <= 5.0) hood[i].push_back({static_cast<std::uint32_t>(j), d});
    }
    std::sort(hood[i].begin(), hood[i].end(), [](const PoseNeighbour& a, const PoseNeighbour& b) {
      return a.distance < b.distance;
    });
  }
  return hood;
}

TEST(Clustering, SeededClustersStayCompactOnAChain) {
  const PoseNeighbourhood hood = line(7, 1.5);
  ClusteringConfig single;
  single.mode = ClusteringConfig::Mode::kSingleLinkage;
  EXPECT_EQ(clusterPoses(hood, single).clusters.size(), 1u);
  const std::vector<double> priority = {0, 0, 0, 9, 0, 0, 0};  // the middle pose seeds first
  const ClusteringResult r = clusterPoses(hood, ClusteringConfig(), priority);
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(r.clusters, (std::vector<std::vector<std::uint32_t>>{{0, 1}, {2, 3, 4}, {5, 6}}));
  EXPECT_FALSE(clusterPoses(hood, ClusteringConfig(), std::vector<double>(3, 1.0)).status.ok());
}

}  // namespace
}  // namespace gs::planner
