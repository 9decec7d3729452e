#pragma once
// Dense square cost matrix, row-major, asymmetric in general. Entries may be +infinity to mark a
// forbidden arc (the ATSP solvers treat it as a penalty and report a tour that needs one as
// infeasible).

#include <cstddef>
#include <stdexcept>
#include <vector>

namespace gs::planner::tsp {

class CostMatrix {
 public:
  CostMatrix() = default;
  explicit CostMatrix(int n, double fill = 0.0)
      : n_(checkedSize(n)), data_(static_cast<std::size_t>(n_) * n_, fill) {}

  int size() const { return n_; }
  double operator()(int from, int to) const { return data_[index(from, to)]; }
  double& operator()(int from, int to) { return data_[index(from, to)]; }
  const std::vector<double>& data() const { return data_; }

  bool isSymmetric(double tolerance = 0.0) const;
  // Largest |c| over finite off-diagonal entries (0 for n < 2).
  double maxAbsFinite() const;

 private:
  static int checkedSize(int n) {
    if (n < 0) throw std::invalid_argument("CostMatrix: negative size");
    return n;
  }
  std::size_t index(int from, int to) const {
    return static_cast<std::size_t>(from) * static_cast<std::size_t>(n_) +
           static_cast<std::size_t>(to);
  }
  int n_ = 0;
  std::vector<double> data_;
};

}  // namespace gs::planner::tsp
