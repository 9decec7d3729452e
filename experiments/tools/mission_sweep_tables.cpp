// `mission sweep`'s aggregation: every run into runs.csv, the cells into the paper's Table II
// / III layout (mean ± std over completed runs) with the flight-safety figures of every run.
#include "gs/experiments/coverage_curve.h"
#include "mission_sweep_internal.h"

#include <algorithm>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

namespace gs::experiments {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Stat {
  double mean = 0, std = 0;
  int n = 0;
};

Stat stat(const std::vector<double>& v) {
  Stat s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= s.n;
  for (double x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = s.n > 1 ? std::sqrt(s.std / (s.n - 1)) : 0.0;
  return s;
}

std::string fixed(double v, int prec) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(prec);
  o << v;
  return o.str();
}

std::string pm(const Stat& s, int prec = 1) {
  if (s.n == 0) return "—";
  return fixed(s.mean, prec) + " ± " + fixed(s.std, prec);
}

std::string minutes(const Stat& s) {
  if (s.n == 0) return "—";
  const int total = static_cast<int>(std::lround(s.mean));
  std::ostringstream o;
  o << total / 60 << "'" << (total % 60 < 10 ? "0" : "") << total % 60 << "'' ± "
    << std::lround(s.std) << " s";
  return o.str();
}

// When the run's coverage curve first reached level_pct; NaN without a curve or if never.
double timeToCoverageOf(const fs::path& run_dir, double level_pct) {
  std::ifstream in(run_dir / "coverage.csv");
  if (!in) return NAN;
  const auto curve = parseCoverageCurve(in);
  if (!curve.ok()) {
    std::cerr << "sweep: " << (run_dir / "coverage.csv").string() << ": " << curve.error().message()
              << '\n';
    return NAN;
  }
  return timeToCoverage(*curve, level_pct).value_or(NAN);
}

std::string ratio(double a, double b) {
  if (!(b > 0.0) || !std::isfinite(a)) return "—";
  return fixed(a / b, 2);
}

// Flight safety of every run of a cell, completed or not.
struct Safety {
  int runs = 0;
  int unsafe = 0;  // runs with any surface crossing
  double min_clearance = std::numeric_limits<double>::infinity();
  double min_separation = std::numeric_limits<double>::infinity();
};

std::string minOf(double v, int prec) { return std::isfinite(v) ? fixed(v, prec) : "—"; }

}  // namespace

std::vector<std::string> writeSweepTables(const SweepOptions& opt,
                                          const std::vector<SweepCell>& cells,
                                          const std::map<std::string, SweepOracle>& oracles) {
  std::vector<std::string> unsafe_runs;
  std::ofstream csv(opt.out / "runs.csv");
  csv << "scenario,uavs,planner,trial,start_set,state,completion_time_s,path_length_m,"
         "coverage_pct,error_mean_cm,error_std_cm,rmse_cm,frames,replans,wall_time_s,"
         "time_to_oracle_coverage_s,min_clearance_m,surface_crossings,min_separation_m,safe\n";
  // A cell of the tables: scenario, fleet size, planner, starts (own or random).
  using Key = std::tuple<std::string, int, std::string, std::string>;
  std::map<Key, std::map<std::string, std::vector<double>>> values;
  std::map<Key, Safety> safety;
  const char* keys[] = {"completion_time_s", "path_length_m", "coverage_pct",
                        "error_mean_cm",     "error_std_cm",  "rmse_cm"};
  for (const auto& c : cells) {
    std::ifstream in(c.dir / "metrics.json");
    const json m = in ? json::parse(in, nullptr, false) : json();
    if (m.is_discarded() || !m.is_object()) continue;
    auto num = [&](const char* k) {
      return m.contains(k) && m[k].is_number() ? m[k].get<double>() : NAN;
    };
    csv << c.label << ',' << c.uavs << ',' << c.planner << ',' << c.trial << ',' << c.start_set
        << ',' << m.value("state", "?");
    for (const char* k : keys) csv << ',' << num(k);
    // The time the run reached the coverage the oracle's viewpoints give (flown and evaluated
    // like the run when the oracle JSON says so): the like-for-like comparison with it (a
    // mission goes on until no ISE is left).
    const auto oracle = oracles.find(c.label);
    const double t_oracle_cov =
        timeToCoverageOf(c.dir, oracle != oracles.end() ? oracle->second.threshold_pct() : 95.0);
    const bool checked = m.contains("safe") && m["safe"].is_boolean();
    const bool safe = !checked || m["safe"].get<bool>();
    csv << ',' << num("frames") << ',' << num("replans") << ',' << num("mission_wall_time_s") << ','
        << t_oracle_cov << ',' << num("min_clearance_m") << ',' << num("surface_crossings") << ','
        << num("min_separation_m") << ',' << (checked ? (safe ? "1" : "0") : "nan") << '\n';
    const Key key{c.label, c.uavs, c.planner, c.starts()};
    Safety& s = safety[key];
    ++s.runs;
    if (!safe) {
      ++s.unsafe;
      unsafe_runs.push_back(c.dir.filename().string() + " (" +
                            std::to_string(m.value("surface_crossings", 0)) + " crossings)");
    }
    if (std::isfinite(num("min_clearance_m")))
      s.min_clearance = std::min(s.min_clearance, num("min_clearance_m"));
    if (std::isfinite(num("min_separation_m")))
      s.min_separation = std::min(s.min_separation, num("min_separation_m"));
    if (m.value("state", "") != "complete") continue;  // tables average completed runs only
    auto& cell_values = values[key];
    for (const char* k : keys) {
      if (std::isfinite(num(k))) cell_values[k].push_back(num(k));
    }
    // Averaged only when every completed run of the cell reached it (NaN marks one that did
    // not, so the mean is not taken over the fast ones alone).
    cell_values["time_to_oracle_coverage_s"].push_back(t_oracle_cov);
  }

  std::ofstream t2(opt.out / "table2.md");
  t2 << "# Table II (measured): mean ± std over completed runs\n\n"
     << "Starts: `own`, the scenario file's; `random`, randomized start sets (`--start-sets`). "
        "The last three columns are over every run of the cell, completed or not: the closest "
        "approach of any UAV to the ground truth, the smallest UAV–UAV distance at equal time, "
        "and the runs in which a UAV flew through the ground truth.\n\n"
     << "| scenario | UAVs | planner | starts | runs | path length [m] | completion time | time "
        "gain vs 1 UAV [%] | coverage [%] | error mean [cm] | error std [cm] | RMSE [cm] | time "
        "÷ oracle | path ÷ oracle | time to the oracle's coverage [s] | that time ÷ oracle | "
        "closest approach [m] | min separation [m] | runs with crossings |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [key, s] : safety) {
    const auto& [label, n, planner, starts] = key;
    static const std::map<std::string, std::vector<double>> kNone;
    const auto found = values.find(key);
    const auto& v = found != values.end() ? found->second : kNone;
    auto get = [&](const char* k) { return v.count(k) ? stat(v.at(k)) : Stat{}; };
    const Stat t = get("completion_time_s");
    std::string gain = "—";
    const auto single = values.find({label, 1, "tsga", starts});
    if (n > 1 && t.n > 0 && single != values.end()) {
      const double t1 = stat(single->second.at("completion_time_s")).mean;
      gain = fixed(100.0 * (t1 - t.mean) / t1, 1);
    }
    t2 << "| " << label << " | " << n << " | " << (n == 1 ? "single" : planner) << " | " << starts
       << " | " << t.n << " | " << pm(get("path_length_m")) << " | " << minutes(t) << " | " << gain
       << " | " << pm(get("coverage_pct")) << " | " << pm(get("error_mean_cm"), 2) << " | "
       << pm(get("error_std_cm"), 2) << " | " << pm(get("rmse_cm"), 2) << " | ";
    const std::vector<double> reach = v.count("time_to_oracle_coverage_s")
                                          ? v.at("time_to_oracle_coverage_s")
                                          : std::vector<double>{};
    const bool all_reached =
        std::all_of(reach.begin(), reach.end(), [](double x) { return std::isfinite(x); });
    const Stat r = all_reached ? stat(reach) : Stat{};
    const auto oracle = oracles.find(label);
    const auto o = oracle != oracles.end()
                       ? oracle->second.fleets.find(n)
                       : std::map<int, std::pair<double, double>>::const_iterator{};
    if (oracle == oracles.end() || o == oracle->second.fleets.end()) {
      t2 << "— | — | " << (r.n ? pm(r, 0) : "—") << " | — | ";
    } else {
      t2 << (t.n ? ratio(t.mean, o->second.first) : "—") << " | "
         << (t.n ? ratio(get("path_length_m").mean, o->second.second) : "—") << " | "
         << (r.n ? pm(r, 0) : "—") << " | " << (r.n ? ratio(r.mean, o->second.first) : "—")
         << " | ";
    }
    t2 << minOf(s.min_clearance, 3) << " | " << minOf(s.min_separation, 2) << " | " << s.unsafe
       << " of " << s.runs << " |\n";
  }
  std::ofstream t3(opt.out / "table3.md");
  t3 << "# Table III (measured): TSGA vs NNB gains, (NNB − TSGA) / NNB\n\n"
     << "| scenario | UAVs | starts | path-length gain [%] | completion-time gain [%] "
        "|\n|---|---|---|---|---|\n";
  for (const auto& [key, v] : values) {
    const auto& [label, n, planner, starts] = key;
    if (planner != "tsga" || n == 1) continue;
    const auto nnb = values.find({label, n, "nnb", starts});
    if (nnb == values.end()) continue;
    auto gain = [&](const char* k) {
      if (!v.count(k) || !nnb->second.count(k)) return std::string("—");
      const double a = stat(v.at(k)).mean, b = stat(nnb->second.at(k)).mean;
      return fixed(100.0 * (b - a) / b, 1);
    };
    t3 << "| " << label << " | " << n << " | " << starts << " | " << gain("path_length_m") << " | "
       << gain("completion_time_s") << " |\n";
  }
  t2 << "\nOracle (known map: greedy viewpoint set cover, TSP tour (iterated local search) split "
        "over the fleet; the "
        "share of the coverable surface it covers by its own count";
  bool any_flown = false;
  for (const auto& [label, oracle] : oracles) {
    t2 << (label == oracles.begin()->first ? ": " : ", ") << label << " " << std::fixed
       << std::setprecision(1) << oracle.coverage_pct << " %" << std::defaultfloat;
    any_flown = any_flown || std::isfinite(oracle.flown_coverage_pct);
  }
  if (any_flown) {
    t2 << "; its viewpoints flown, mapped and evaluated as a mission, the level the time to "
          "the oracle's coverage is taken at";
    bool first = true;
    for (const auto& [label, oracle] : oracles) {
      if (!std::isfinite(oracle.flown_coverage_pct)) continue;
      t2 << (first ? ": " : ", ") << label << " " << std::fixed << std::setprecision(1)
         << oracle.flown_coverage_pct << " %" << std::defaultfloat;
      first = false;
    }
  }
  t2 << "):\n\n"
     << "| scenario | UAVs | completion time [s] | path length [m] |\n|---|---|---|---|\n";
  for (const auto& [label, oracle] : oracles) {
    for (const auto& [n, tp] : oracle.fleets) {
      t2 << "| " << label << " | " << n << " | " << std::lround(tp.first) << " | "
         << std::lround(tp.second) << " |\n";
    }
  }
  return unsafe_runs;
}

}  // namespace gs::experiments
