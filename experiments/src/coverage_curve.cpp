#include "gs/experiments/coverage_curve.h"

#include <cmath>
#include <istream>
#include <sstream>
#include <string>

namespace gs::experiments {

protocol::Result<std::vector<CoverageSample>> parseCoverageCurve(std::istream& csv) {
  std::vector<CoverageSample> curve;
  std::string line;
  int line_no = 0;
  if (!std::getline(csv, line)) return protocol::makeError("coverage.csv", "empty file");
  ++line_no;
  if (line.rfind("t,coverage_pct", 0) != 0)
    return protocol::makeError("coverage.csv:1", "expected the header t,coverage_pct");
  while (std::getline(csv, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const std::string where = "coverage.csv:" + std::to_string(line_no);
    std::istringstream row(line);
    CoverageSample s;
    char comma = 0;
    if (!(row >> s.t_s >> comma >> s.coverage_pct) || comma != ',')
      return protocol::makeError(where, "expected two numbers: t,coverage_pct");
    std::string rest;
    if (row >> rest) return protocol::makeError(where, "unexpected text after coverage_pct");
    if (!std::isfinite(s.t_s) || s.t_s < 0.0)
      return protocol::makeError(where, "t must be a finite time >= 0");
    if (!curve.empty() && s.t_s < curve.back().t_s)
      return protocol::makeError(where, "t goes backwards");
    if (!(s.coverage_pct >= 0.0 && s.coverage_pct <= 100.0))
      return protocol::makeError(where, "coverage_pct must be in [0, 100]");
    curve.push_back(s);
  }
  return curve;
}

std::optional<double> timeToCoverage(std::span<const CoverageSample> curve, double level_pct) {
  for (std::size_t i = 0; i < curve.size(); ++i) {
    if (curve[i].coverage_pct < level_pct) continue;
    if (i == 0) return curve[0].t_s;
    const CoverageSample& a = curve[i - 1];
    const CoverageSample& b = curve[i];
    const double rise = b.coverage_pct - a.coverage_pct;  // > 0: a was below the level
    return a.t_s + (level_pct - a.coverage_pct) / rise * (b.t_s - a.t_s);
  }
  return std::nullopt;
}

}  // namespace gs::experiments
