#pragma once
// A run's surface coverage against sim time, as `mission run --coverage-every` writes it
// (OUT/coverage.csv: a "t,coverage_pct" header, then one row per evaluation), and the time a
// run first reached a given coverage: `mission sweep` compares that with the oracle, which
// plans for a set share of the surface rather than for "no ISE left".

#include <iosfwd>
#include <optional>
#include <span>
#include <vector>

#include "gs/protocol/result.h"

namespace gs::experiments {

struct CoverageSample {
  double t_s = 0.0;           // sim time
  double coverage_pct = 0.0;  // [0, 100]
};

// Rows must have finite t >= 0, non-decreasing, and coverage in [0, 100]; the error names the
// line. An empty body (header only) is a valid, empty curve.
protocol::Result<std::vector<CoverageSample>> parseCoverageCurve(std::istream& csv);

// The first time the curve reaches level_pct, interpolated linearly between the two samples
// around it (coverage is evaluated every N sim seconds); nullopt if it never does.
std::optional<double> timeToCoverage(std::span<const CoverageSample> curve, double level_pct);

}  // namespace gs::experiments
