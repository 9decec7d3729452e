#include "gs/planner/allocation/cluster_graph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace gs::planner::allocation {
namespace {

TEST(ClusterGraph, UtilityIsEquationThree) {
  auto g = ClusterGraph::sized(2, 1);
  g.gain = {0.25, 0.75};
  g.lambda_tc = 0.3;
  g.lambda_ic = 0.03;
  g.inter(g.uavNode(0), 1) = 4.0;
  g.intra(g.uavNode(0), 1) = 10.0;
  EXPECT_DOUBLE_EQ(g.utility(g.uavNode(0), 1), 0.75 * std::exp(-0.3 * 4.0 - 0.03 * 10.0));
  g.inter(0, 1) = 2.0;
  g.setIntra(1, 1.0);
  EXPECT_DOUBLE_EQ(g.utility(0, 1), 0.75 * std::exp(-0.6 - 0.03));
  EXPECT_DOUBLE_EQ(g.intra(g.uavNode(0), 1), 1.0);
  EXPECT_NO_THROW(g.validate());
}

TEST(ClusterGraph, UnreachableClusterHasNoUtility) {
  auto g = ClusterGraph::sized(2, 1);
  g.gain = {1.0, 1.0};
  g.inter(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(g.utility(0, 1), 0.0);
  EXPECT_NO_THROW(g.validate());
}

TEST(ClusterGraph, ValidateNamesTheBadField) {
  auto expect_bad = [](ClusterGraph g, const std::string& word) {
    try {
      g.validate();
      ADD_FAILURE() << "accepted a graph with bad " << word;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  auto g = ClusterGraph::sized(3, 2);
  auto bad = g;
  bad.gain.pop_back();
  expect_bad(bad, "gain");
  bad = g;
  bad.gain[1] = -0.1;
  expect_bad(bad, "gain");
  bad = g;
  bad.inter_length.resize(3);
  expect_bad(bad, "inter_length");
  bad = g;
  bad.intra(4, 2) = std::nan("");
  expect_bad(bad, "intra_length");
  bad = g;
  bad.inter(0, 1) = -1.0;
  expect_bad(bad, "inter_length");
  bad = g;
  bad.lambda_tc = -0.3;
  expect_bad(bad, "lambda_tc");
  EXPECT_THROW(ClusterGraph::sized(-1, 2), std::invalid_argument);
}

}  // namespace
}  // namespace gs::planner::allocation
