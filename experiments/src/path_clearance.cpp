#include "gs/experiments/path_clearance.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <istream>
#include <iterator>
#include <map>
#include <string>

namespace gs::experiments {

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

PathClearance pathClearance(const sim::RaycastScene& ground_truth,
                            std::span<const PathSample> samples, double radius, double search_m) {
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
    const sim::ClosestPoint cp = ground_truth.closestPoint(p, static_cast<float>(search_m));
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
    sim::Ray ray;
    ray.origin = p;
    ray.direction = leg / length;
    ray.t_far = length;
    const sim::RayHit hit = ground_truth.intersect(ray);
    if (!hit.hit()) continue;
    ++c.surface_crossings;
    const double f = static_cast<double>(hit.t) / length;
    const double t_hit = s.t_s + f * (n.t_s - s.t_s);
    if (c.first_crossing_uav < 0 || t_hit < c.first_crossing_t_s) {
      c.first_crossing_uav = s.uav;
      c.first_crossing_t_s = t_hit;
      c.first_crossing_W = s.position_W + f * (n.position_W - s.position_W);
    }
  }
  return c;
}

namespace {

// One UAV's samples in time order.
struct Track {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;

  Eigen::Vector3d lerp(std::size_t i, double at) const {
    const double f = (at - t[i]) / (t[i + 1] - t[i]);
    return p[i] + f * (p[i + 1] - p[i]);
  }
  // Position just after `at` (the later sample when several share a time).
  Eigen::Vector3d right(double at) const {
    const auto it = std::upper_bound(t.begin(), t.end(), at);
    if (it == t.begin()) return p.front();
    const std::size_t i = static_cast<std::size_t>(it - t.begin()) - 1;
    return i + 1 == t.size() ? p.back() : lerp(i, at);
  }
  // Position just before `at` (the earlier sample when several share a time).
  Eigen::Vector3d left(double at) const {
    const auto it = std::lower_bound(t.begin(), t.end(), at);
    if (it == t.end()) return p.back();
    if (it == t.begin()) return p.front();
    return lerp(static_cast<std::size_t>(it - t.begin()) - 1, at);
  }
};

}  // namespace

PathSeparation pathSeparation(std::span<const PathSample> samples) {
  std::map<int, std::vector<const PathSample*>> by_uav;
  for (const PathSample& s : samples) by_uav[s.uav].push_back(&s);
  std::vector<std::pair<int, Track>> tracks;
  for (auto& [uav, list] : by_uav) {
    std::stable_sort(list.begin(), list.end(),
                     [](const PathSample* a, const PathSample* b) { return a->t_s < b->t_s; });
    Track tr;
    for (const PathSample* s : list) {
      tr.t.push_back(s->t_s);
      tr.p.push_back(s->position_W);
    }
    tracks.emplace_back(uav, std::move(tr));
  }
  PathSeparation best;
  auto consider = [&](int a, int b, double t, const Eigen::Vector3d& pa,
                      const Eigen::Vector3d& pb) {
    const double d = (pb - pa).norm();
    if (d < best.min_separation_m) best = {d, a, b, t, pa, pb};
  };
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    for (std::size_t j = i + 1; j < tracks.size(); ++j) {
      const auto& [ua, A] = tracks[i];
      const auto& [ub, B] = tracks[j];
      std::vector<double> times;
      std::merge(A.t.begin(), A.t.end(), B.t.begin(), B.t.end(), std::back_inserter(times));
      times.erase(std::unique(times.begin(), times.end()), times.end());
      for (std::size_t k = 0; k < times.size(); ++k) {
        const double t0 = times[k];
        const Eigen::Vector3d a0 = A.right(t0), b0 = B.right(t0);
        consider(ua, ub, t0, a0, b0);
        if (k + 1 == times.size()) break;
        // Both move linearly on (t0, t1): the relative position is d0 + s (d1 - d0).
        const double t1 = times[k + 1];
        const Eigen::Vector3d a1 = A.left(t1), b1 = B.left(t1);
        const Eigen::Vector3d d0 = b0 - a0, dd = (b1 - a1) - d0;
        const double dd2 = dd.squaredNorm();
        const double s = dd2 > 0.0 ? std::clamp(-d0.dot(dd) / dd2, 0.0, 1.0) : 0.0;
        if (s > 0.0) consider(ua, ub, t0 + s * (t1 - t0), a0 + s * (a1 - a0), b0 + s * (b1 - b0));
      }
    }
  }
  return best;
}

}  // namespace gs::experiments
