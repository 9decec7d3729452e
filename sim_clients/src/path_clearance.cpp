#include "gs/sim/path_clearance.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <istream>
#include <map>
#include <string>

namespace gs::sim {

protocol::Result<std::vector<PathSample>> parsePaths(std::istream& csv) {
  std::vector<PathSample> out;
  std::map<int, double> last_t;
  std::string line;
  if (!std::getline(csv, line)) return protocol::makeError("paths.csv", "empty file");
  if (line.rfind("uav,t,x,y,z,yaw", 0) != 0)
    return protocol::makeError("paths.csv:1", "expected the header uav,t,x,y,z,yaw");
  int line_no = 1;
  while (std::getline(csv, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const std::string where = "paths.csv:" + std::to_string(line_no);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // Exactly six comma-separated fields, each a whole number (no empty or trailing text).
    double f[6];
    std::size_t start = 0;
    int n = 0;
    for (; n < 6 && start <= line.size(); ++n) {
      const std::size_t end = std::min(line.find(',', start), line.size());
      const std::string field = line.substr(start, end - start);
      char* stop = nullptr;
      f[n] = std::strtod(field.c_str(), &stop);
      if (field.empty() || stop != field.c_str() + field.size()) break;
      start = end + 1;
    }
    if (n < 6) return protocol::makeError(where, "expected six numbers: uav,t,x,y,z,yaw");
    if (start <= line.size()) return protocol::makeError(where, "unexpected text after yaw");
    const double uav = f[0], t = f[1], x = f[2], y = f[3], z = f[4], yaw = f[5];
    if (!(uav >= 0 && uav < 1000 && uav == std::floor(uav)))
      return protocol::makeError(where, "uav must be an integer in [0, 1000)");
    if (!std::isfinite(t) || t < 0.0)
      return protocol::makeError(where, "t must be a finite time >= 0");
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !std::isfinite(yaw))
      return protocol::makeError(where, "pose must be finite");
    const auto it = last_t.find(static_cast<int>(uav));
    if (it != last_t.end() && t < it->second)
      return protocol::makeError(where, "t goes backwards for this UAV");
    last_t[static_cast<int>(uav)] = t;
    out.push_back({static_cast<int>(uav), t, Eigen::Vector3d(x, y, z)});
  }
  return out;
}

PathClearance pathClearance(const RaycastScene& ground_truth, std::span<const PathSample> samples,
                            double radius, double search_m) {
  PathClearance c;
  c.samples = samples.size();
  // The next sample of the same UAV (rows of several UAVs may interleave).
  std::vector<std::size_t> next(samples.size(), samples.size());
  std::map<int, std::size_t> open;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto it = open.find(samples[i].uav);
    if (it != open.end()) next[it->second] = i;
    open[samples[i].uav] = i;
  }
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const PathSample& s = samples[i];
    const Eigen::Vector3f p = s.position_W.cast<float>();
    const ClosestPoint cp = ground_truth.closestPoint(p, static_cast<float>(search_m));
    const double d = cp.found() ? cp.distance : std::numeric_limits<double>::infinity();
    if (d < c.min_clearance_m) {
      c.min_clearance_m = d;
      c.min_uav = s.uav;
      c.min_t_s = s.t_s;
      c.min_position_W = s.position_W;
    }
    if (next[i] == samples.size()) continue;
    const PathSample& n = samples[next[i]];
    if (d < radius) c.time_within_radius_s += n.t_s - s.t_s;
    const Eigen::Vector3f leg = (n.position_W - s.position_W).cast<float>();
    const float length = leg.norm();
    if (length <= 0.f) continue;
    Ray ray;
    ray.origin = p;
    ray.direction = leg / length;
    ray.t_far = length;
    if (ground_truth.occluded(ray)) ++c.surface_crossings;
  }
  return c;
}

}  // namespace gs::sim
