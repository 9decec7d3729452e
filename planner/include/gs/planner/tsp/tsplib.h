#pragma once
// TSPLIB 95 reader (TYPE TSP, ATSP and TOUR) and TOUR writer. The reader takes the file's text
// (the library does no I/O) and is strict: a file comes from outside, so anything it does not
// understand is an error naming the line and the field.

#include <array>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "gs/planner/tsp/cost_matrix.h"

namespace gs::planner::tsp {

class TsplibError : public std::runtime_error {
 public:
  TsplibError(int line, std::string field, const std::string& message);
  int line() const { return line_; }  // 1-based; 0 when the file as a whole is at fault
  const std::string& field() const { return field_; }

 private:
  int line_;
  std::string field_;
};

enum class TsplibType { kTsp, kAtsp, kTour };
enum class EdgeWeightType { kNone, kExplicit, kEuc2d, kEuc3d, kCeil2d, kAtt, kGeo, kMan2d, kMax2d };

struct TsplibProblem {
  std::string name;
  std::string comment;
  TsplibType type = TsplibType::kTsp;
  int dimension = 0;
  EdgeWeightType edge_weight_type = EdgeWeightType::kNone;
  std::string edge_weight_format;             // as written, for EXPLICIT
  std::vector<std::array<double, 3>> coords;  // NODE_COORD_SECTION, by node index
  CostMatrix weights;                         // EDGE_WEIGHT_SECTION expanded to full
  std::vector<int> tour;                      // TOUR_SECTION, 0-based

  // TSPLIB distance between nodes i and j (0-based), with TSPLIB's rounding.
  double distance(int i, int j) const;
  // The full n x n matrix (the diagonal is 0 for coordinate types).
  CostMatrix costMatrix() const;
};

// Largest DIMENSION accepted: the solver keeps a dense matrix.
inline constexpr int kTsplibMaxDimension = 5000;

TsplibProblem parseTsplib(std::string_view text);

// TSPLIB TOUR file: 1-based node ids, -1, EOF; the cost goes in the COMMENT line.
std::string formatTour(std::string_view name, std::span<const int> tour, double cost);

}  // namespace gs::planner::tsp
