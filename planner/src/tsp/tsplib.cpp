#include "gs/planner/tsp/tsplib.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <utility>

namespace gs::planner::tsp {

TsplibError::TsplibError(int line, std::string field, const std::string& message)
    : std::runtime_error("TSPLIB " + (line > 0 ? "line " + std::to_string(line) + ", " : "") +
                         field + ": " + message),
      line_(line),
      field_(std::move(field)) {}

namespace {

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\f\v");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\f\v");
  return s.substr(b, e - b + 1);
}

std::vector<std::string_view> tokens(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::string_view(" \t\r\f\v").find(s[i]) != std::string_view::npos) ++i;
    const std::size_t b = i;
    while (i < s.size() && std::string_view(" \t\r\f\v").find(s[i]) == std::string_view::npos) ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
  return out;
}

bool parseInt(std::string_view t, long& out) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

bool parseReal(std::string_view t, double& out) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
  return r.ec == std::errc() && r.ptr == t.data() + t.size() && std::isfinite(out);
}

std::string quoted(std::string_view t) {
  std::string s(t.substr(0, 40));
  return "'" + s + (t.size() > 40 ? "...'" : "'");
}

bool looksNumeric(std::string_view t) {
  double d;
  return parseReal(t, d);
}

class Parser {
 public:
  explicit Parser(std::string_view text) {
    std::size_t b = 0;
    while (b <= text.size()) {
      const std::size_t e = text.find('\n', b);
      lines_.push_back(text.substr(b, e == std::string_view::npos ? text.size() - b : e - b));
      if (e == std::string_view::npos) break;
      b = e + 1;
    }
  }

  TsplibProblem parse() {
    while (next_ < lines_.size()) {
      const int ln = lineNo();
      const std::string_view line = trim(lines_[next_++]);
      if (line.empty()) continue;
      std::string_view key, value;
      if (const auto colon = line.find(':'); colon != std::string_view::npos) {
        key = trim(line.substr(0, colon));
        value = trim(line.substr(colon + 1));
      } else {
        const auto ws = line.find_first_of(" \t");
        key = line.substr(0, ws);
        value = ws == std::string_view::npos ? std::string_view{} : trim(line.substr(ws));
      }
      if (key == "EOF") break;
      if (key.size() > 8 && key.substr(key.size() - 8) == "_SECTION") {
        if (!value.empty()) fail(ln, std::string(key), "unexpected text " + quoted(value));
        section(ln, key);
        continue;
      }
      header(ln, key, value);
    }
    finish();
    return std::move(p_);
  }

 private:
  [[noreturn]] static void fail(int line, const std::string& field, const std::string& msg) {
    throw TsplibError(line, field, msg);
  }
  int lineNo() const { return static_cast<int>(next_) + 1; }

  void once(int ln, std::string_view key) {
    for (const auto& k : seen_)
      if (k == key) fail(ln, std::string(key), "given twice");
    seen_.emplace_back(key);
  }

  void header(int ln, std::string_view key, std::string_view value) {
    const std::string field(key);
    if (looksNumeric(key) && !last_section_.empty())
      fail(ln, last_section_, "more entries than the section should hold");
    once(ln, key);
    if (key == "NAME") {
      p_.name = std::string(value);
    } else if (key == "COMMENT") {
      p_.comment = std::string(value);
    } else if (key == "TYPE") {
      if (value == "TSP")
        p_.type = TsplibType::kTsp;
      else if (value == "ATSP")
        p_.type = TsplibType::kAtsp;
      else if (value == "TOUR")
        p_.type = TsplibType::kTour;
      else
        fail(ln, field, "unsupported type " + quoted(value) + " (TSP, ATSP or TOUR)");
      have_type_ = true;
    } else if (key == "DIMENSION") {
      long d = 0;
      if (!parseInt(value, d) || d < 1)
        fail(ln, field, "expected a positive integer, got " + quoted(value));
      if (d > kTsplibMaxDimension)
        fail(ln, field,
             std::to_string(d) + " nodes exceed the limit of " +
                 std::to_string(kTsplibMaxDimension));
      p_.dimension = static_cast<int>(d);
    } else if (key == "EDGE_WEIGHT_TYPE") {
      static const std::pair<std::string_view, EdgeWeightType> kTypes[] = {
          {"EXPLICIT", EdgeWeightType::kExplicit}, {"EUC_2D", EdgeWeightType::kEuc2d},
          {"EUC_3D", EdgeWeightType::kEuc3d},      {"CEIL_2D", EdgeWeightType::kCeil2d},
          {"ATT", EdgeWeightType::kAtt},           {"GEO", EdgeWeightType::kGeo},
          {"MAN_2D", EdgeWeightType::kMan2d},      {"MAX_2D", EdgeWeightType::kMax2d}};
      for (const auto& [name, type] : kTypes)
        if (value == name) p_.edge_weight_type = type;
      if (p_.edge_weight_type == EdgeWeightType::kNone)
        fail(ln, field, "unsupported edge weight type " + quoted(value));
    } else if (key == "EDGE_WEIGHT_FORMAT") {
      static const std::string_view kFormats[] = {
          "FULL_MATRIX", "UPPER_ROW", "LOWER_ROW",      "UPPER_DIAG_ROW", "LOWER_DIAG_ROW",
          "UPPER_COL",   "LOWER_COL", "UPPER_DIAG_COL", "LOWER_DIAG_COL"};
      bool ok = false;
      for (auto f : kFormats) ok = ok || value == f;
      if (!ok) fail(ln, field, "unsupported edge weight format " + quoted(value));
      p_.edge_weight_format = std::string(value);
    } else if (key == "NODE_COORD_TYPE") {
      if (value != "TWOD_COORDS" && value != "THREED_COORDS" && value != "NO_COORDS")
        fail(ln, field, "unsupported node coordinate type " + quoted(value));
      node_coord_type_ = std::string(value);
    } else if (key == "DISPLAY_DATA_TYPE") {
      if (value != "COORD_DISPLAY" && value != "TWOD_DISPLAY" && value != "NO_DISPLAY")
        fail(ln, field, "unsupported display data type " + quoted(value));
    } else {
      fail(ln, field, "unknown keyword");
    }
  }

  void needDimension(int ln, std::string_view section) const {
    if (p_.dimension == 0) fail(ln, std::string(section), "section before DIMENSION");
  }

  void section(int ln, std::string_view key) {
    const std::string field(key);
    once(ln, key);
    last_section_ = field;
    if (key == "NODE_COORD_SECTION") {
      needDimension(ln, key);
      nodeCoords(ln);
    } else if (key == "EDGE_WEIGHT_SECTION") {
      needDimension(ln, key);
      edgeWeights(ln);
    } else if (key == "DISPLAY_DATA_SECTION") {
      needDimension(ln, key);
      skipNodeLines(ln, field);
    } else if (key == "TOUR_SECTION") {
      needDimension(ln, key);
      tourSection(ln);
    } else if (key == "FIXED_EDGES_SECTION") {
      needDimension(ln, key);
      fixedEdges(ln);
    } else {
      fail(ln, field, "unsupported section");
    }
  }

  // Next non-blank line if it holds data; `ln` tracks the last non-blank line for errors.
  bool nextDataLine(std::vector<std::string_view>& toks, int& ln) {
    while (next_ < lines_.size()) {
      toks = tokens(lines_[next_]);
      if (toks.empty()) {
        ++next_;
        continue;
      }
      ln = lineNo();
      if (!looksNumeric(toks.front())) return false;  // the next keyword: leave it
      ++next_;
      return true;
    }
    return false;
  }

  int nodeId(int ln, const std::string& field, std::string_view t, std::vector<char>& seen) {
    long id = 0;
    if (!parseInt(t, id)) fail(ln, field, "expected a node id, got " + quoted(t));
    if (id < 1 || id > p_.dimension)
      fail(ln, field,
           "node id " + std::to_string(id) + " outside 1.." + std::to_string(p_.dimension));
    if (seen[static_cast<std::size_t>(id - 1)])
      fail(ln, field, "node " + std::to_string(id) + " listed twice");
    seen[static_cast<std::size_t>(id - 1)] = 1;
    return static_cast<int>(id - 1);
  }

  void nodeCoords(int section_line) {
    const std::string field = "NODE_COORD_SECTION";
    const bool three = node_coord_type_ == "THREED_COORDS" ||
                       (node_coord_type_.empty() && p_.edge_weight_type == EdgeWeightType::kEuc3d);
    const std::size_t want = three ? 4 : 3;
    p_.coords.assign(static_cast<std::size_t>(p_.dimension), {0.0, 0.0, 0.0});
    std::vector<char> seen(static_cast<std::size_t>(p_.dimension), 0);
    int ln = section_line;
    std::vector<std::string_view> toks;
    for (int k = 0; k < p_.dimension; ++k) {
      if (!nextDataLine(toks, ln))
        fail(ln, field,
             "expected " + std::to_string(p_.dimension) + " node lines, got " + std::to_string(k));
      if (toks.size() != want)
        fail(ln, field,
             "expected id and " + std::to_string(want - 1) + " coordinates, got " +
                 std::to_string(toks.size()) + " fields");
      const int id = nodeId(ln, field, toks[0], seen);
      for (std::size_t c = 1; c < want; ++c)
        if (!parseReal(toks[c], p_.coords[static_cast<std::size_t>(id)][c - 1]))
          fail(ln, field,
               "coordinate " + std::to_string(c) + " of node " + std::to_string(id + 1) +
                   " is not a finite number: " + quoted(toks[c]));
    }
    have_coords_ = true;
  }

  void skipNodeLines(int section_line, const std::string& field) {
    int ln = section_line;
    std::vector<std::string_view> toks;
    std::vector<char> seen(static_cast<std::size_t>(p_.dimension), 0);
    for (int k = 0; k < p_.dimension; ++k) {
      if (!nextDataLine(toks, ln))
        fail(ln, field, "expected " + std::to_string(p_.dimension) + " node lines");
      nodeId(ln, field, toks[0], seen);
    }
  }

  void edgeWeights(int section_line) {
    const std::string field = "EDGE_WEIGHT_SECTION";
    if (p_.edge_weight_type != EdgeWeightType::kExplicit)
      fail(section_line, field, "needs EDGE_WEIGHT_TYPE: EXPLICIT before it");
    if (p_.edge_weight_format.empty())
      fail(section_line, field, "needs EDGE_WEIGHT_FORMAT before it");
    std::string fmt = p_.edge_weight_format;
    // A column-wise triangle of a symmetric matrix is the row-wise opposite triangle.
    if (fmt == "UPPER_COL") fmt = "LOWER_ROW";
    if (fmt == "LOWER_COL") fmt = "UPPER_ROW";
    if (fmt == "UPPER_DIAG_COL") fmt = "LOWER_DIAG_ROW";
    if (fmt == "LOWER_DIAG_COL") fmt = "UPPER_DIAG_ROW";
    if (fmt != "FULL_MATRIX" && p_.type == TsplibType::kAtsp)
      fail(section_line, field, "an ATSP needs EDGE_WEIGHT_FORMAT: FULL_MATRIX");
    const int n = p_.dimension;
    std::vector<std::pair<int, int>> cells;
    cells.reserve(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const bool take = fmt == "FULL_MATRIX" || (fmt == "UPPER_ROW" && j > i) ||
                          (fmt == "LOWER_ROW" && j < i) || (fmt == "UPPER_DIAG_ROW" && j >= i) ||
                          (fmt == "LOWER_DIAG_ROW" && j <= i);
        if (take) cells.emplace_back(i, j);
      }
    p_.weights = CostMatrix(n, 0.0);
    std::size_t k = 0;
    int ln = section_line;
    std::vector<std::string_view> toks;
    while (k < cells.size()) {
      if (!nextDataLine(toks, ln))
        fail(
            ln, field,
            "ends after " + std::to_string(k) + " of " + std::to_string(cells.size()) + " entries");
      for (std::string_view t : toks) {
        if (k == cells.size())
          fail(ln, field, "more entries than the " + std::to_string(cells.size()) + " expected");
        double w = 0.0;
        if (!parseReal(t, w))
          fail(ln, field,
               "entry " + std::to_string(k + 1) + " is not a finite number: " + quoted(t));
        const auto [i, j] = cells[k++];
        p_.weights(i, j) = w;
        if (fmt != "FULL_MATRIX") p_.weights(j, i) = w;
      }
    }
    have_weights_ = true;
  }

  void tourSection(int section_line) {
    const std::string field = "TOUR_SECTION";
    std::vector<char> seen(static_cast<std::size_t>(p_.dimension), 0);
    int ln = section_line;
    std::vector<std::string_view> toks;
    bool done = false;
    while (!done) {
      if (!nextDataLine(toks, ln)) fail(ln, field, "ends without the terminating -1");
      for (std::size_t t = 0; t < toks.size(); ++t) {
        if (toks[t] == "-1") {
          if (t + 1 != toks.size()) fail(ln, field, "text after the terminating -1");
          done = true;
          break;
        }
        p_.tour.push_back(nodeId(ln, field, toks[t], seen));
      }
    }
    if (static_cast<int>(p_.tour.size()) != p_.dimension)
      fail(ln, field,
           "lists " + std::to_string(p_.tour.size()) + " of " + std::to_string(p_.dimension) +
               " nodes");
    have_tour_ = true;
  }

  void fixedEdges(int section_line) {
    const std::string field = "FIXED_EDGES_SECTION";
    int ln = section_line;
    std::vector<std::string_view> toks;
    for (;;) {
      if (!nextDataLine(toks, ln)) fail(ln, field, "ends without the terminating -1");
      if (toks.size() == 1 && toks[0] == "-1") return;
      if (toks.size() != 2) fail(ln, field, "expected two node ids per line");
      for (auto t : toks) {
        long id = 0;
        if (!parseInt(t, id) || id < 1 || id > p_.dimension)
          fail(ln, field, "bad node id " + quoted(t));
      }
    }
  }

  void finish() {
    if (!have_type_) fail(0, "TYPE", "missing");
    if (p_.dimension == 0) fail(0, "DIMENSION", "missing");
    if (p_.type == TsplibType::kTour) {
      if (!have_tour_) fail(0, "TOUR_SECTION", "missing");
      return;
    }
    if (have_tour_) fail(0, "TOUR_SECTION", "only allowed in a TOUR file");
    if (p_.edge_weight_type == EdgeWeightType::kNone) fail(0, "EDGE_WEIGHT_TYPE", "missing");
    if (p_.edge_weight_type == EdgeWeightType::kExplicit) {
      if (!have_weights_) fail(0, "EDGE_WEIGHT_SECTION", "missing");
      if (p_.type == TsplibType::kTsp && !p_.weights.isSymmetric()) {
        for (int i = 0; i < p_.dimension; ++i)
          for (int j = i + 1; j < p_.dimension; ++j)
            if (p_.weights(i, j) != p_.weights(j, i))
              fail(0, "EDGE_WEIGHT_SECTION",
                   "TYPE TSP but the matrix is not symmetric at nodes " + std::to_string(i + 1) +
                       " and " + std::to_string(j + 1));
      }
    } else if (!have_coords_) {
      fail(0, "NODE_COORD_SECTION", "missing");
    }
  }

  std::vector<std::string_view> lines_;
  std::size_t next_ = 0;
  TsplibProblem p_;
  std::vector<std::string> seen_;
  std::string node_coord_type_;
  std::string last_section_;
  bool have_type_ = false, have_coords_ = false, have_weights_ = false, have_tour_ = false;
};

double nint(double x) { return std::floor(x + 0.5); }

double geoRadians(double x) {
  const double pi = 3.141592;
  const double deg = std::trunc(x);
  return pi * (deg + 5.0 * (x - deg) / 3.0) / 180.0;
}

}  // namespace

TsplibProblem parseTsplib(std::string_view text) { return Parser(text).parse(); }

double TsplibProblem::distance(int i, int j) const {
  if (edge_weight_type == EdgeWeightType::kExplicit) return weights(i, j);
  if (i == j) return 0.0;
  const auto& a = coords[static_cast<std::size_t>(i)];
  const auto& b = coords[static_cast<std::size_t>(j)];
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  switch (edge_weight_type) {
    case EdgeWeightType::kEuc2d:
      return nint(std::sqrt(dx * dx + dy * dy));
    case EdgeWeightType::kEuc3d:
      return nint(std::sqrt(dx * dx + dy * dy + dz * dz));
    case EdgeWeightType::kCeil2d:
      return std::ceil(std::sqrt(dx * dx + dy * dy));
    case EdgeWeightType::kAtt: {
      const double r = std::sqrt((dx * dx + dy * dy) / 10.0);
      const double t = nint(r);
      return t < r ? t + 1.0 : t;
    }
    case EdgeWeightType::kGeo: {
      const double rrr = 6378.388;
      const double lat_i = geoRadians(a[0]), lon_i = geoRadians(a[1]);
      const double lat_j = geoRadians(b[0]), lon_j = geoRadians(b[1]);
      const double q1 = std::cos(lon_i - lon_j), q2 = std::cos(lat_i - lat_j),
                   q3 = std::cos(lat_i + lat_j);
      const double arg = std::clamp(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3), -1.0, 1.0);
      return std::trunc(rrr * std::acos(arg) + 1.0);
    }
    case EdgeWeightType::kMan2d:
      return nint(std::abs(dx) + std::abs(dy));
    case EdgeWeightType::kMax2d:
      return std::max(nint(std::abs(dx)), nint(std::abs(dy)));
    default:
      throw std::logic_error("TsplibProblem::distance: no edge weights");
  }
}

CostMatrix TsplibProblem::costMatrix() const {
  if (edge_weight_type == EdgeWeightType::kExplicit) return weights;
  CostMatrix c(dimension);
  for (int i = 0; i < dimension; ++i)
    for (int j = i + 1; j < dimension; ++j) c(i, j) = c(j, i) = distance(i, j);
  return c;
}

std::string formatTour(std::string_view name, std::span<const int> tour, double cost) {
  std::ostringstream out;
  out.precision(17);
  out << "NAME : " << name << "\n";
  if (std::abs(cost) < 1e15 && cost == std::round(cost))
    out << "COMMENT : Length = " << static_cast<std::int64_t>(cost) << "\n";
  else
    out << "COMMENT : Length = " << cost << "\n";
  out << "TYPE : TOUR\nDIMENSION : " << tour.size() << "\nTOUR_SECTION\n";
  for (int v : tour) out << v + 1 << "\n";
  out << "-1\nEOF\n";
  return out.str();
}

}  // namespace gs::planner::tsp
