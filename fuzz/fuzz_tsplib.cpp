// libFuzzer harness: the TSPLIB 95 reader of the planner (what gs-tsp reads). Input: the file's
// text. The reader's only way to refuse is TsplibError; any other exception escapes and is a
// finding. A small problem that parses must give its full cost matrix and distances.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_check.h"
#include "gs/planner/tsp/tsplib.h"

using gs::planner::tsp::TsplibError;
using gs::planner::tsp::TsplibProblem;
using gs::planner::tsp::TsplibType;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  TsplibProblem p;
  try {
    p = gs::planner::tsp::parseTsplib(text);
  } catch (const TsplibError& e) {
    GS_FUZZ_CHECK(e.what() != nullptr);
    return 0;
  }
  GS_FUZZ_CHECK(p.dimension >= 0 && p.dimension <= gs::planner::tsp::kTsplibMaxDimension);
  for (int v : p.tour) GS_FUZZ_CHECK(v >= 0 && v < p.dimension);
  if (p.type != TsplibType::kTour && p.dimension <= 64) {
    const auto m = p.costMatrix();
    GS_FUZZ_CHECK(m.size() == p.dimension);
    for (int i = 0; i < p.dimension; ++i) {
      for (int j = 0; j < p.dimension; ++j) (void)p.distance(i, j);
    }
  }
  return 0;
}
