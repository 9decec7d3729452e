#include "gs/experiments/coverage_curve.h"

#include <gtest/gtest.h>

#include <sstream>

namespace gs::experiments {
namespace {

protocol::Result<std::vector<CoverageSample>> parse(const std::string& text) {
  std::istringstream in(text);
  return parseCoverageCurve(in);
}

TEST(CoverageCurve, ParsesWhatMissionRunWrites) {
  const auto r = parse("t,coverage_pct\n0,2.009\n60,7.005\n120,12.045\n\n2748.6,97.270\n");
  ASSERT_TRUE(r.ok()) << r.error().message();
  ASSERT_EQ(r->size(), 4u);
  EXPECT_DOUBLE_EQ((*r)[1].t_s, 60.0);
  EXPECT_DOUBLE_EQ((*r)[1].coverage_pct, 7.005);
  EXPECT_DOUBLE_EQ((*r)[3].t_s, 2748.6);
  const auto header_only = parse("t,coverage_pct\n");
  ASSERT_TRUE(header_only.ok());
  EXPECT_TRUE(header_only->empty());
}

TEST(CoverageCurve, RejectsMalformedRowsNamingTheLine) {
  struct Bad {
    const char* text;
    const char* field;
  };
  for (const Bad& b : {Bad{"", "coverage.csv"}, Bad{"time,cov\n0,1\n", "coverage.csv:1"},
                       Bad{"t,coverage_pct\n0,1\nx,2\n", "coverage.csv:3"},
                       Bad{"t,coverage_pct\n0;1\n", "coverage.csv:2"},
                       Bad{"t,coverage_pct\n0,1,5\n", "coverage.csv:2"},
                       Bad{"t,coverage_pct\n-1,1\n", "coverage.csv:2"},
                       Bad{"t,coverage_pct\n10,1\n5,2\n", "coverage.csv:3"},
                       Bad{"t,coverage_pct\n0,101\n", "coverage.csv:2"},
                       Bad{"t,coverage_pct\n0,nan\n", "coverage.csv:2"}}) {
    const auto r = parse(b.text);
    ASSERT_FALSE(r.ok()) << b.text;
    EXPECT_EQ(r.error().field, b.field) << b.text;
  }
}

TEST(CoverageCurve, TimeToCoverageInterpolatesBetweenEvaluations) {
  const std::vector<CoverageSample> curve = {
      {0, 2.0}, {60, 50.0}, {120, 90.0}, {180, 96.0}, {240, 97.0}};
  EXPECT_DOUBLE_EQ(*timeToCoverage(curve, 95.0), 120.0 + 60.0 * 5.0 / 6.0);
  EXPECT_DOUBLE_EQ(*timeToCoverage(curve, 90.0), 120.0);  // reached exactly at a sample
  EXPECT_DOUBLE_EQ(*timeToCoverage(curve, 1.0), 0.0);     // already there at the start
  EXPECT_FALSE(timeToCoverage(curve, 97.5).has_value());  // never reached
  EXPECT_FALSE(timeToCoverage({}, 10.0).has_value());
  // A dip (noise can unmap a little surface) does not hide the first crossing.
  const std::vector<CoverageSample> dip = {{0, 0.0}, {60, 96.0}, {120, 94.0}, {180, 97.0}};
  EXPECT_DOUBLE_EQ(*timeToCoverage(dip, 95.0), 60.0 * 95.0 / 96.0);
}

}  // namespace
}  // namespace gs::experiments
