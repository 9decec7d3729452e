#include "gs/planner/tsp/tsplib.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace gs::planner::tsp {
namespace {

const char* kEuc2d = R"(NAME : square
COMMENT : four corners of a 3 x 4 rectangle
TYPE : TSP
DIMENSION : 4
EDGE_WEIGHT_TYPE : EUC_2D
NODE_COORD_SECTION
1 0 0
2 3 0
3 3 4
4 0.0 4e0
EOF
)";

TEST(Tsplib, ParsesEuc2d) {
  const TsplibProblem p = parseTsplib(kEuc2d);
  EXPECT_EQ(p.name, "square");
  EXPECT_EQ(p.type, TsplibType::kTsp);
  EXPECT_EQ(p.dimension, 4);
  EXPECT_EQ(p.edge_weight_type, EdgeWeightType::kEuc2d);
  const CostMatrix c = p.costMatrix();
  EXPECT_EQ(c(0, 1), 3.0);
  EXPECT_EQ(c(0, 2), 5.0);
  EXPECT_EQ(c(3, 0), 4.0);
}

TEST(Tsplib, RoundingOfEachDistanceType) {
  auto make = [](const std::string& type, const std::string& coords) {
    return parseTsplib("TYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: " + type +
                       "\nNODE_COORD_SECTION\n" + coords + "EOF\n");
  };
  // sqrt(2) = 1.414: nint 1, ceil 2.
  EXPECT_EQ(make("EUC_2D", "1 0 0\n2 1 1\n").distance(0, 1), 1.0);
  EXPECT_EQ(make("CEIL_2D", "1 0 0\n2 1 1\n").distance(0, 1), 2.0);
  // sqrt(3) = 1.732 -> 2.
  EXPECT_EQ(make("EUC_3D", "1 0 0 0\n2 1 1 1\n").distance(0, 1), 2.0);
  // ATT: r = sqrt(100/10) = 3.162, nint 3 < r -> 4.
  EXPECT_EQ(make("ATT", "1 0 0\n2 10 0\n").distance(0, 1), 4.0);
  EXPECT_EQ(make("MAN_2D", "1 0 0\n2 3 4\n").distance(0, 1), 7.0);
  EXPECT_EQ(make("MAX_2D", "1 0 0\n2 3 4\n").distance(0, 1), 4.0);
  // GEO: one degree of longitude on the equator is ~111 km (TSPLIB adds 1 and truncates).
  EXPECT_EQ(make("GEO", "1 0 0\n2 0 1\n").distance(0, 1), 112.0);
}

TEST(Tsplib, ParsesExplicitFullMatrixAtsp) {
  const TsplibProblem p = parseTsplib(R"(NAME: tiny
TYPE: ATSP
DIMENSION: 3
EDGE_WEIGHT_TYPE: EXPLICIT
EDGE_WEIGHT_FORMAT: FULL_MATRIX
EDGE_WEIGHT_SECTION
 9999 1 2
 3 9999
 4 5 6 9999
EOF)");
  EXPECT_EQ(p.type, TsplibType::kAtsp);
  EXPECT_EQ(p.weights(0, 1), 1.0);
  EXPECT_EQ(p.weights(1, 0), 3.0);
  EXPECT_EQ(p.weights(1, 2), 4.0);
  EXPECT_EQ(p.weights(2, 1), 6.0);
}

TEST(Tsplib, TriangularFormatsGiveTheSameMatrix) {
  // Symmetric 4 x 4: d(1,2)=1 d(1,3)=2 d(1,4)=3 d(2,3)=4 d(2,4)=5 d(3,4)=6.
  const std::pair<const char*, const char*> cases[] = {
      {"UPPER_ROW", "1 2 3\n4 5\n6\n"},
      {"LOWER_ROW", "1\n2 4\n3 5 6\n"},
      {"UPPER_DIAG_ROW", "0 1 2 3\n0 4 5\n0 6\n0\n"},
      {"LOWER_DIAG_ROW", "0\n1 0\n2 4 0\n3 5 6 0\n"},
      {"UPPER_COL", "1\n2 4\n3 5 6\n"},
      {"LOWER_DIAG_COL", "0 1 2 3\n0 4 5\n0 6\n0\n"},
      {"FULL_MATRIX", "0 1 2 3\n1 0 4 5\n2 4 0 6\n3 5 6 0\n"}};
  for (const auto& [format, body] : cases) {
    const TsplibProblem p = parseTsplib(
        std::string("TYPE: TSP\nDIMENSION: 4\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: ") +
        format + "\nEDGE_WEIGHT_SECTION\n" + body + "EOF\n");
    const CostMatrix c = p.costMatrix();
    EXPECT_EQ(c(0, 1), 1.0) << format;
    EXPECT_EQ(c(3, 0), 3.0) << format;
    EXPECT_EQ(c(2, 1), 4.0) << format;
    EXPECT_EQ(c(2, 3), 6.0) << format;
    EXPECT_TRUE(c.isSymmetric()) << format;
  }
}

TEST(Tsplib, ParsesTourFiles) {
  const TsplibProblem p =
      parseTsplib("NAME: t\nTYPE: TOUR\nDIMENSION: 4\nTOUR_SECTION\n1 3\n2\n4\n-1\nEOF\n");
  EXPECT_EQ(p.type, TsplibType::kTour);
  EXPECT_EQ(p.tour, (std::vector<int>{0, 2, 1, 3}));
}

TEST(Tsplib, TourWriterRoundTrips) {
  const std::vector<int> tour{2, 0, 1, 3};
  const std::string text = formatTour("x.tour", tour, 1234.0);
  EXPECT_NE(text.find("COMMENT : Length = 1234\n"), std::string::npos);
  const TsplibProblem p = parseTsplib(text);
  EXPECT_EQ(p.tour, tour);
  EXPECT_EQ(p.name, "x.tour");
}

// Each malformed file must fail with the line and the field at fault (line 0: the file as a
// whole, e.g. a missing section).
struct BadCase {
  const char* text;
  int line;
  const char* field;
};

TEST(Tsplib, RejectsMalformedFilesNamingLineAndField) {
  const std::string coords =
      "TYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n";
  const std::string full =
      "TYPE: ATSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n"
      "EDGE_WEIGHT_SECTION\n";
  const std::vector<std::tuple<std::string, int, std::string>> cases = {
      {"TYPE: TSP\nDIMENSION: abc\n", 2, "DIMENSION"},
      {"TYPE: TSP\nDIMENSION: -3\n", 2, "DIMENSION"},
      {"TYPE: TSP\nDIMENSION: 99999999\n", 2, "DIMENSION"},
      {"TYPE: CVRP\n", 1, "TYPE"},
      {"TYPE: TSP\nTYPE: TSP\n", 2, "TYPE"},
      {"TYPE: TSP\nFOO: 1\n", 2, "FOO"},
      {"TYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: XRAY\n", 3, "EDGE_WEIGHT_TYPE"},
      {"TYPE: TSP\nNODE_COORD_SECTION\n1 0 0\n", 2, "NODE_COORD_SECTION"},
      {coords + "1 0 0\n2 1\n", 6, "NODE_COORD_SECTION"},
      {coords + "1 0 0\n1 1 1\n", 6, "NODE_COORD_SECTION"},
      {coords + "1 0 0\n3 1 1\n", 6, "NODE_COORD_SECTION"},
      {coords + "1 0 0\n2 x 1\n", 6, "NODE_COORD_SECTION"},
      {coords + "1 0 0\n2 nan 1\n", 6, "NODE_COORD_SECTION"},
      {coords + "1 0 0\nEOF\n", 6, "NODE_COORD_SECTION"},
      {coords + "1 0 0\n2 1 1\n3 4 4\n", 7, "NODE_COORD_SECTION"},
      {full + "0 1\n2\nEOF\n", 8, "EDGE_WEIGHT_SECTION"},
      {full + "0 1\n2 0 7\nEOF\n", 7, "EDGE_WEIGHT_SECTION"},
      {full + "0 1\n2 0\n5\nEOF\n", 8, "EDGE_WEIGHT_SECTION"},
      {full + "0 1\n2 zero\nEOF\n", 7, "EDGE_WEIGHT_SECTION"},
      {"TYPE: ATSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: UPPER_ROW\n"
       "EDGE_WEIGHT_SECTION\n1\nEOF\n",
       5, "EDGE_WEIGHT_SECTION"},
      {"TYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EUC_2D\nEDGE_WEIGHT_SECTION\n1\nEOF\n", 4,
       "EDGE_WEIGHT_SECTION"},
      {"TYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_SECTION\n1\nEOF\n", 4,
       "EDGE_WEIGHT_SECTION"},
      {"TYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n"
       "EDGE_WEIGHT_SECTION\n0 1\n2 0\nEOF\n",
       0, "EDGE_WEIGHT_SECTION"},
      {"TYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EUC_2D\n", 0, "NODE_COORD_SECTION"},
      {"DIMENSION: 2\nEDGE_WEIGHT_TYPE: EUC_2D\n", 0, "TYPE"},
      {"TYPE: TSP\nEDGE_WEIGHT_TYPE: EUC_2D\n", 0, "DIMENSION"},
      {"TYPE: TOUR\nDIMENSION: 3\nTOUR_SECTION\n1 2 3\n", 4, "TOUR_SECTION"},
      {"TYPE: TOUR\nDIMENSION: 3\nTOUR_SECTION\n1 2 -1\n", 4, "TOUR_SECTION"},
      {"TYPE: TOUR\nDIMENSION: 3\nTOUR_SECTION\n1 2 2 -1\n", 4, "TOUR_SECTION"},
      {"TYPE: TOUR\nDIMENSION: 3\n", 0, "TOUR_SECTION"},
      {"TYPE: TSP\nDIMENSION: 2\nDEMAND_SECTION\n", 3, "DEMAND_SECTION"},
  };
  for (const auto& [text, line, field] : cases) {
    try {
      parseTsplib(text);
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const TsplibError& e) {
      EXPECT_EQ(e.line(), line) << e.what() << "\n" << text;
      EXPECT_EQ(e.field(), field) << e.what() << "\n" << text;
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos);
    }
  }
}

TEST(Tsplib, GarbageNeverCrashes) {
  std::string junk = "TYPE: TSP\nDIMENSION: 5\nEDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n";
  for (int i = 0; i < 200; ++i) {
    junk += static_cast<char>(32 + (i * 37) % 95);
    if (i % 9 == 0) junk += '\n';
    EXPECT_THROW(parseTsplib(junk), TsplibError);
  }
}

}  // namespace
}  // namespace gs::planner::tsp
