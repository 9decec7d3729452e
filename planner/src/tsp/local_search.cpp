#include "gs/planner/tsp/local_search.h"

#include <algorithm>
#include <chrono>
#include <deque>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace gs::planner::tsp {

double CostMatrix::maxAbsFinite() const {
  double m = 0.0;
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j) {
      const double c = (*this)(i, j);
      if (i != j && std::isfinite(c)) m = std::max(m, std::abs(c));
    }
  return m;
}

bool CostMatrix::isSymmetric(double tolerance) const {
  for (int i = 0; i < n_; ++i)
    for (int j = i + 1; j < n_; ++j)
      if (!(std::abs((*this)(i, j) - (*this)(j, i)) <= tolerance)) return false;
  return true;
}

SymmetricInstance SymmetricInstance::dense(CostMatrix costs) {
  for (double c : costs.data())
    if (!std::isfinite(c))
      throw std::invalid_argument("SymmetricInstance::dense: costs must be finite");
  if (!costs.isSymmetric())
    throw std::invalid_argument("SymmetricInstance::dense: cost matrix is not symmetric");
  SymmetricInstance s;
  s.size_ = costs.size();
  s.scale_ = costs.maxAbsFinite();
  s.dense_ = std::move(costs);
  return s;
}

SymmetricInstance SymmetricInstance::jonkerVolgenant(const CostMatrix& atsp) {
  for (double c : atsp.data())
    if (std::isnan(c) || c == -std::numeric_limits<double>::infinity())
      throw std::invalid_argument("SymmetricInstance::jonkerVolgenant: NaN or -inf cost");
  SymmetricInstance s;
  s.size_ = 2 * atsp.size();
  s.atsp_ = &atsp;
  s.scale_ = atsp.maxAbsFinite();
  // Any improving move that removed a forced edge would have to recover `penalty` from at most
  // 2n finite edges of |cost| <= scale each.
  s.penalty_ = 4.0 * static_cast<double>(s.size_ + 1) * std::max(s.scale_, 1e-9) + 1.0;
  return s;
}

double tourCost(const SymmetricInstance& instance, std::span<const int> order) {
  double sum = 0.0;
  const std::size_t n = order.size();
  for (std::size_t i = 0; i < n; ++i) sum += instance.cost(order[i], order[(i + 1) % n]);
  return sum;
}

std::vector<int> nearestNeighbourTour(const SymmetricInstance& instance, int start) {
  const int n = instance.size();
  if (n == 0) return {};
  if (start < 0 || start >= n) throw std::invalid_argument("nearestNeighbourTour: bad start");
  std::vector<char> used(static_cast<std::size_t>(n), 0);
  std::vector<int> order;
  order.reserve(static_cast<std::size_t>(n));
  int cur = start;
  used[static_cast<std::size_t>(cur)] = 1;
  order.push_back(cur);
  for (int step = 1; step < n; ++step) {
    int best = -1;
    double best_cost = std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j) {
      if (used[static_cast<std::size_t>(j)]) continue;
      const double c = instance.cost(cur, j);
      if (best < 0 || c < best_cost) best = j, best_cost = c;
    }
    used[static_cast<std::size_t>(best)] = 1;
    order.push_back(best);
    cur = best;
  }
  return order;
}

namespace {

// Own generator so that a seed gives the same kicks with every standard library.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  int below(int m) { return static_cast<int>(next() % static_cast<std::uint64_t>(m)); }

 private:
  std::uint64_t state_;
};

using Clock = std::chrono::steady_clock;

class Engine {
 public:
  Engine(const SymmetricInstance& inst, const SolverConfig& cfg, Clock::time_point deadline,
         bool has_deadline)
      : inst_(inst),
        cfg_(cfg),
        n_(inst.size()),
        k_(std::max(1, std::min(cfg.neighbours, inst.size() - 1))),
        nbr_(static_cast<std::size_t>(n_) * static_cast<std::size_t>(k_)),
        built_(static_cast<std::size_t>(n_), 0),
        pos_(static_cast<std::size_t>(n_)),
        in_queue_(static_cast<std::size_t>(n_), 0),
        eps_(1e-10 * std::max(1.0, inst.scale())),
        deadline_(deadline),
        has_deadline_(has_deadline) {}

  void setTour(std::vector<int> order) {
    order_ = std::move(order);
    for (int i = 0; i < n_; ++i) pos_[static_cast<std::size_t>(order_[i])] = i;
    cost_ = tourCost(inst_, order_);
  }
  const std::vector<int>& order() const { return order_; }
  double cost() const { return cost_; }
  long moves() const { return moves_; }

  void push(int x) {
    if (in_queue_[static_cast<std::size_t>(x)]) return;
    in_queue_[static_cast<std::size_t>(x)] = 1;
    queue_.push_back(x);
  }
  void clearQueue() {
    for (int x : queue_) in_queue_[static_cast<std::size_t>(x)] = 0;
    queue_.clear();
  }

  bool timedOut() {
    if (!has_deadline_) return false;
    if ((++clock_checks_ & 63) != 0) return timed_out_;
    timed_out_ = Clock::now() >= deadline_;
    return timed_out_;
  }

  void run(bool two_opt_only) {
    while (!queue_.empty()) {
      if (timedOut()) return;
      const int t = queue_.front();
      queue_.pop_front();
      in_queue_[static_cast<std::size_t>(t)] = 0;
      while (improve(t, two_opt_only)) {
        ++moves_;
        if (timedOut()) return;
      }
    }
  }

  // Segment-local double bridge A B C D -> A D C B (a non-sequential 4-change the sequential
  // moves cannot undo in one step). Cuts avoid forced edges so the transform stays feasible.
  bool kick(SplitMix64& rng) {
    const int max_len = std::min(cfg_.kick_segment, (n_ - 1) / 3);
    if (max_len < 1) return false;
    for (int attempt = 0; attempt < 8; ++attempt) {
      long x[4];
      x[0] = rng.below(n_);
      if (forcedAfter(x[0])) ++x[0];
      for (int i = 1; i < 4; ++i) {
        x[i] = x[i - 1] + 1 + rng.below(max_len);
        if (forcedAfter(x[i])) ++x[i];
      }
      if (x[3] - x[0] > n_ - 1) continue;
      auto at = [&](long p) { return order_[static_cast<std::size_t>(p % n_)]; };
      const int a = at(x[0]), b1 = at(x[0] + 1), b2 = at(x[1]), c1 = at(x[1] + 1);
      const int c2 = at(x[2]), d1 = at(x[2] + 1), d2 = at(x[3]), e = at(x[3] + 1);
      if (forcedAfter(x[0]) || forcedAfter(x[1]) || forcedAfter(x[2]) || forcedAfter(x[3]))
        continue;
      const double delta =
          c(a, d1) + c(d2, c1) + c(c2, b1) + c(b2, e) - c(a, b1) - c(b2, c1) - c(c2, d1) - c(d2, e);
      std::vector<int> piece;
      piece.reserve(static_cast<std::size_t>(x[3] - x[0]));
      for (long p = x[2] + 1; p <= x[3]; ++p) piece.push_back(at(p));
      for (long p = x[1] + 1; p <= x[2]; ++p) piece.push_back(at(p));
      for (long p = x[0] + 1; p <= x[1]; ++p) piece.push_back(at(p));
      for (std::size_t i = 0; i < piece.size(); ++i) {
        const auto p = static_cast<std::size_t>((x[0] + 1 + static_cast<long>(i)) % n_);
        order_[p] = piece[i];
        pos_[static_cast<std::size_t>(piece[i])] = static_cast<int>(p);
      }
      cost_ += delta;
      for (int v : {a, b1, b2, c1, c2, d1, d2, e}) push(v);
      return true;
    }
    return false;
  }

 private:
  double c(int a, int b) const { return inst_.cost(a, b); }
  int succ(int x) const {
    const int p = pos_[static_cast<std::size_t>(x)] + 1;
    return order_[static_cast<std::size_t>(p == n_ ? 0 : p)];
  }
  int pred(int x) const {
    const int p = pos_[static_cast<std::size_t>(x)];
    return order_[static_cast<std::size_t>(p == 0 ? n_ - 1 : p - 1)];
  }
  int nxt(int x, bool fwd) const { return fwd ? succ(x) : pred(x); }
  int prv(int x, bool fwd) const { return fwd ? pred(x) : succ(x); }
  bool forcedAfter(long p) const {
    return inst_.isForced(order_[static_cast<std::size_t>(p % n_)],
                          order_[static_cast<std::size_t>((p + 1) % n_)]);
  }
  // b lies on the path from a to c (inclusive) walking in direction fwd.
  bool between(int a, int b, int c, bool fwd) const {
    if (!fwd) std::swap(a, c);
    const int pa = pos_[static_cast<std::size_t>(a)], pb = pos_[static_cast<std::size_t>(b)],
              pc = pos_[static_cast<std::size_t>(c)];
    if (pa <= pc) return pa <= pb && pb <= pc;
    return pb >= pa || pb <= pc;
  }

  std::span<const int> neighbours(int x) {
    const auto base = static_cast<std::size_t>(x) * static_cast<std::size_t>(k_);
    if (!built_[static_cast<std::size_t>(x)]) {
      scratch_.clear();
      // In the transform only the other side can be a useful neighbour (same-side edges cost
      // the penalty), which halves the scan.
      int lo = 0, hi = n_;
      if (inst_.isTransform()) {
        const int half = inst_.atspSize();
        lo = x < half ? half : 0;
        hi = x < half ? n_ : half;
      }
      for (int y = lo; y < hi; ++y)
        if (y != x) scratch_.emplace_back(c(x, y), y);
      for (int y = 0; static_cast<int>(scratch_.size()) < k_; ++y)
        if (y != x && (y < lo || y >= hi)) scratch_.emplace_back(c(x, y), y);
      const auto k = static_cast<std::ptrdiff_t>(k_);
      std::partial_sort(scratch_.begin(), scratch_.begin() + k, scratch_.end());
      for (int i = 0; i < k_; ++i) nbr_[base + static_cast<std::size_t>(i)] = scratch_[i].second;
      built_[static_cast<std::size_t>(x)] = 1;
    }
    return {nbr_.data() + base, static_cast<std::size_t>(k_)};
  }

  // Reverses the path x..y (walking forward), or the complementary path when shorter: both
  // give the same cyclic tour.
  void reversePath(int x, int y) {
    int i = pos_[static_cast<std::size_t>(x)], j = pos_[static_cast<std::size_t>(y)];
    int len = ((j - i) % n_ + n_) % n_ + 1;
    if (2 * len > n_) {
      i = pos_[static_cast<std::size_t>(succ(y))];
      j = pos_[static_cast<std::size_t>(pred(x))];
      len = n_ - len;
    }
    for (int s = 0; s < len / 2; ++s) {
      const int u = order_[static_cast<std::size_t>(i)], v = order_[static_cast<std::size_t>(j)];
      order_[static_cast<std::size_t>(i)] = v;
      order_[static_cast<std::size_t>(j)] = u;
      pos_[static_cast<std::size_t>(v)] = i;
      pos_[static_cast<std::size_t>(u)] = j;
      i = i + 1 == n_ ? 0 : i + 1;
      j = j == 0 ? n_ - 1 : j - 1;
    }
  }
  // Removes edges (a,b), (c,d) and adds (a,c), (b,d); b and d lie on the same side of a and c.
  void flip(int a, int b, int c, int d) {
    if (succ(a) == b)
      reversePath(b, c);
    else
      reversePath(a, d);
  }

  bool improve(int t1, bool two_opt_only) {
    for (bool fwd : {true, false}) {
      if (try2opt(t1, fwd)) return true;
      if (two_opt_only) continue;
      if (cfg_.use_or3opt && tryOr3opt(t1, fwd)) return true;
      if (cfg_.use_or_opt && tryOrOpt(t1, fwd)) return true;
    }
    return false;
  }

  bool try2opt(int t1, bool fwd) {
    const int t2 = nxt(t1, fwd);
    const double d12 = c(t1, t2);
    for (int t3 : neighbours(t2)) {
      const double g1 = d12 - c(t2, t3);
      if (g1 <= eps_) break;
      const int t4 = prv(t3, fwd);
      if (t3 == t1 || t4 == t2) continue;
      const double gain = g1 + c(t3, t4) - c(t4, t1);
      if (gain > eps_) {
        flip(t2, t1, t3, t4);
        cost_ -= gain;
        for (int v : {t1, t2, t3, t4}) push(v);
        return true;
      }
    }
    return false;
  }

  // Sequential 3-opt without reversal: t1 t2..t5 t6..t3 t4 -> t1 t6..t3 t2..t5 t4.
  bool tryOr3opt(int t1, bool fwd) {
    const int t2 = nxt(t1, fwd);
    const double d12 = c(t1, t2);
    for (int t3 : neighbours(t2)) {
      const double g1 = d12 - c(t2, t3);
      if (g1 <= eps_) break;
      if (t3 == t1 || t3 == nxt(t2, fwd)) continue;
      const int t4 = nxt(t3, fwd);
      if (t4 == t1) continue;
      const double g2 = g1 + c(t3, t4);
      for (int t5 : neighbours(t4)) {
        const double g3 = g2 - c(t4, t5);
        if (g3 <= eps_) break;
        if (t5 == t3 || !between(t2, t5, t3, fwd)) continue;
        const int t6 = nxt(t5, fwd);
        const double gain = g3 + c(t5, t6) - c(t6, t1);
        if (gain > eps_) {
          flip(t1, t2, t3, t4);
          flip(t1, t3, t6, t5);
          flip(t3, t5, t2, t4);
          cost_ -= gain;
          for (int v : {t1, t2, t3, t4, t5, t6}) push(v);
          return true;
        }
      }
    }
    return false;
  }

  // Moves the segment of L nodes starting at t1 (walking fwd) between c and one of its tour
  // neighbours d, in whichever orientation puts end e next to c.
  bool tryOrOpt(int t1, bool fwd) {
    int seg[8];
    const int max_seg = std::min(cfg_.max_segment, 8);
    for (int len = 1; len <= max_seg && n_ >= len + 3; ++len) {
      seg[0] = t1;
      for (int i = 1; i < len; ++i) seg[i] = nxt(seg[i - 1], fwd);
      const int s1 = seg[0], s2 = seg[len - 1];
      const int p = prv(s1, fwd), nx = nxt(s2, fwd);
      const double removal = c(p, s1) + c(s2, nx) - c(p, nx);
      if (removal <= eps_) continue;
      auto in_seg = [&](int v) { return std::find(seg, seg + len, v) != seg + len; };
      for (int side = 0; side < 2; ++side) {
        const int e = side == 0 ? s1 : s2, o = side == 0 ? s2 : s1;
        for (int cn : neighbours(e)) {
          const double g = removal - c(cn, e);
          if (g <= eps_) break;
          if (in_seg(cn)) continue;
          for (int d : {succ(cn), pred(cn)}) {
            if (in_seg(d)) continue;
            const double gain = g - c(o, d) + c(cn, d);
            if (gain > eps_) {
              applyOrOpt(seg, len, fwd, cn, d, e);
              cost_ -= gain;
              for (int v : {p, nx, s1, s2, cn, d}) push(v);
              return true;
            }
          }
        }
      }
    }
    return false;
  }

  void applyOrOpt(const int* seg, int len, bool fwd, int cn, int d, int e) {
    std::vector<int> rest;
    rest.reserve(static_cast<std::size_t>(n_));
    for (int v = nxt(seg[len - 1], fwd); v != seg[0]; v = nxt(v, fwd)) rest.push_back(v);
    const int m = static_cast<int>(rest.size());
    int ic = -1, id = -1;
    for (int i = 0; i < m; ++i) {
      if (rest[static_cast<std::size_t>(i)] == cn) ic = i;
      if (rest[static_cast<std::size_t>(i)] == d) id = i;
    }
    const bool d_follows = id == (ic + 1) % m;
    const int after = d_follows ? ic : id;
    // Inserted after `after`; the end next to c must come first when c is `after`.
    const bool e_first = d_follows;
    std::vector<int> piece(seg, seg + len);
    if ((piece.front() == e) != e_first) std::reverse(piece.begin(), piece.end());
    order_.clear();
    for (int i = 0; i < m; ++i) {
      order_.push_back(rest[static_cast<std::size_t>(i)]);
      if (i == after) order_.insert(order_.end(), piece.begin(), piece.end());
    }
    for (int i = 0; i < n_; ++i) pos_[static_cast<std::size_t>(order_[i])] = i;
  }

  const SymmetricInstance& inst_;
  const SolverConfig& cfg_;
  int n_;
  int k_;
  std::vector<int> nbr_;
  std::vector<char> built_;
  std::vector<std::pair<double, int>> scratch_;
  std::vector<int> order_;
  std::vector<int> pos_;
  std::deque<int> queue_;
  std::vector<char> in_queue_;
  double cost_ = 0.0;
  double eps_;
  long moves_ = 0;
  Clock::time_point deadline_;
  bool has_deadline_;
  unsigned clock_checks_ = 0;
  bool timed_out_ = false;
};

void checkPermutation(std::span<const int> order, int n, const char* what) {
  if (static_cast<int>(order.size()) != n)
    throw std::invalid_argument(std::string(what) + ": tour has " + std::to_string(order.size()) +
                                " nodes, instance has " + std::to_string(n));
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  for (int v : order) {
    if (v < 0 || v >= n || seen[static_cast<std::size_t>(v)])
      throw std::invalid_argument(std::string(what) + ": tour is not a permutation");
    seen[static_cast<std::size_t>(v)] = 1;
  }
}

Tour runSolve(const SymmetricInstance& instance, const SolverConfig& config,
              std::span<const int> initial, std::span<const int> active, SolveStats* stats,
              bool two_opt_only) {
  const int n = instance.size();
  SplitMix64 rng(config.seed);
  Tour result;
  if (!initial.empty()) {
    checkPermutation(initial, n, "solveSymmetric");
    result.order.assign(initial.begin(), initial.end());
  } else if (n > 0) {
    result.order = nearestNeighbourTour(instance, rng.below(n));
  }
  for (int v : active)
    if (v < 0 || v >= n) throw std::invalid_argument("solveSymmetric: active node out of range");
  if (n <= 3) {
    result.cost = tourCost(instance, result.order);
    return result;
  }
  const bool has_deadline = config.time_limit_s > 0.0;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(has_deadline ? config.time_limit_s : 0.0));
  Engine engine(instance, config, deadline, has_deadline);
  engine.setTour(std::move(result.order));
  if (active.empty()) {
    for (int v : engine.order()) engine.push(v);
  } else {
    for (int v : active) engine.push(v);
  }
  engine.run(two_opt_only);
  std::vector<int> best = engine.order();
  double best_cost = engine.cost();
  const double eps = 1e-10 * std::max(1.0, instance.scale());
  SolveStats local;
  for (int k = 0; !two_opt_only && k < config.max_kicks && !engine.timedOut(); ++k) {
    if (!engine.kick(rng)) break;
    ++local.kicks;
    engine.run(false);
    if (engine.cost() < best_cost - eps) {
      best = engine.order();
      best_cost = engine.cost();
      ++local.accepted_kicks;
    } else {
      engine.clearQueue();
      engine.setTour(best);
    }
  }
  local.moves = engine.moves();
  if (stats) *stats = local;
  result.order = std::move(best);
  result.cost = tourCost(instance, result.order);
  return result;
}

}  // namespace

Tour solveSymmetric(const SymmetricInstance& instance, const SolverConfig& config,
                    std::span<const int> initial, std::span<const int> active, SolveStats* stats) {
  return runSolve(instance, config, initial, active, stats, false);
}

Tour twoOptOnly(const SymmetricInstance& instance, std::span<const int> initial, int neighbours) {
  SolverConfig config;
  config.neighbours = neighbours;
  config.max_kicks = 0;
  return runSolve(instance, config, initial, {}, nullptr, true);
}

}  // namespace gs::planner::tsp
