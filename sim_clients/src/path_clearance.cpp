#include "gs/sim/path_clearance.h"

#include <cmath>
#include <istream>
#include <map>
#include <sstream>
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
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream row(line);
    long long uav = -1;
    double t = 0, x = 0, y = 0, z = 0, yaw = 0;
    if (!(row >> uav >> t >> x >> y >> z >> yaw))
      return protocol::makeError(where, "expected six numbers: uav,t,x,y,z,yaw");
    std::string rest;
    if (row >> rest) return protocol::makeError(where, "unexpected text after yaw");
    if (uav < 0 || uav >= 1000) return protocol::makeError(where, "uav must be in [0, 1000)");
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
