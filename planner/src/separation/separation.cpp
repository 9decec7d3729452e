#include "gs/planner/separation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace gs::planner {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double yawDistance(double a, double b) {
  double d = std::remainder(a - b, 2.0 * std::numbers::pi);
  return std::abs(d);
}

// Earliest s in [0, dt] with |r0 + v·s| < threshold, or inf.
double firstBelow(const Eigen::Vector3d& r0, const Eigen::Vector3d& v, double dt, double thr) {
  const double c = r0.squaredNorm() - thr * thr;
  if (c < 0.0) return 0.0;
  const double a = v.squaredNorm();
  if (a <= 0.0) return kInf;
  const double b = 2.0 * r0.dot(v);
  const double disc = b * b - 4.0 * a * c;
  if (disc <= 0.0) return kInf;
  const double s1 = (-b - std::sqrt(disc)) / (2.0 * a);
  return s1 >= 0.0 && s1 <= dt ? s1 : kInf;
}

}  // namespace

Trajectory Trajectory::hover(const Eigen::Vector3d& p_W, double t0) {
  Trajectory t;
  t.knots_.push_back({t0, p_W, -1});
  return t;
}

Trajectory Trajectory::fromPlan(const Eigen::Vector3d& start_W, double start_yaw, double t0,
                                std::span<const PlannedWaypoint> waypoints,
                                const MotionModel& model) {
  const double speed = std::max(model.speed, 1e-6);
  const double yaw_rate = std::max(model.yaw_rate, 1e-6);
  Trajectory out = hover(start_W, t0);
  double t = t0;
  Eigen::Vector3d p = start_W;
  double yaw = start_yaw;
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const PlannedWaypoint& w = waypoints[i];
    const int index = static_cast<int>(i);
    const double fly = (w.position_W - p).norm() / speed;
    const double turn = yawDistance(w.yaw, yaw) / yaw_rate;
    // Flies at speed while turning; a turn that takes longer ends hovering at the waypoint.
    t += fly;
    out.knots_.push_back({t, w.position_W, index});
    const double hover = std::max(0.0, turn - fly) + (w.capture ? model.sensing_time : 0.0) +
                         (std::isfinite(w.hold_s) ? std::max(0.0, w.hold_s) : 0.0);
    if (hover > 0.0) {
      t += hover;
      out.knots_.push_back({t, w.position_W, index});
    }
    p = w.position_W;
    yaw = w.yaw;
  }
  return out;
}

Eigen::Vector3d Trajectory::at(double t) const {
  if (!(t > knots_.front().t)) return knots_.front().p_W;
  if (t >= knots_.back().t) return knots_.back().p_W;
  // First knot with time > t; the one before it has time <= t.
  const auto it = std::upper_bound(knots_.begin(), knots_.end(), t,
                                   [](double v, const Knot& k) { return v < k.t; });
  const Knot& b = *it;
  const Knot& a = *(it - 1);
  const double dt = b.t - a.t;
  if (dt <= 0.0) return b.p_W;
  return a.p_W + (b.p_W - a.p_W) * ((t - a.t) / dt);
}

Trajectory Trajectory::delayed(double t, double duration) const {
  if (!(duration > 0.0) || t >= endTime()) return *this;
  Trajectory out;
  const Eigen::Vector3d p = at(t);
  int waypoint = -1;
  for (const Knot& k : knots_) {
    if (k.t <= t) {
      out.knots_.push_back(k);
      waypoint = k.waypoint;
    }
  }
  if (out.knots_.empty() || out.knots_.back().t < t) out.knots_.push_back({t, p, waypoint});
  out.knots_.push_back({t + duration, p, waypoint});
  for (const Knot& k : knots_) {
    if (k.t > t) out.knots_.push_back({k.t + duration, k.p_W, k.waypoint});
  }
  return out;
}

Approach closestApproach(const Trajectory& a, const Trajectory& b, double t_from,
                         double threshold) {
  std::vector<double> times = {t_from};
  for (const auto& k : a.knots())
    if (k.t > t_from) times.push_back(k.t);
  for (const auto& k : b.knots())
    if (k.t > t_from) times.push_back(k.t);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  Approach best;
  best.distance = kInf;
  best.first_below_t = kInf;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double t0 = times[i];
    const Eigen::Vector3d r0 = a.at(t0) - b.at(t0);
    if (r0.norm() < best.distance) {
      best.distance = r0.norm();
      best.t = t0;
    }
    if (i + 1 == times.size()) {  // both hover from here on
      if (best.first_below_t == kInf && r0.norm() < threshold) best.first_below_t = t0;
      break;
    }
    const double dt = times[i + 1] - t0;
    const Eigen::Vector3d v = (a.at(times[i + 1]) - b.at(times[i + 1]) - r0) / dt;
    if (best.first_below_t == kInf) {
      const double s = firstBelow(r0, v, dt, threshold);
      if (s < kInf) best.first_below_t = t0 + s;
    }
    const double vv = v.squaredNorm();
    if (vv > 0.0) {
      const double s = std::clamp(-r0.dot(v) / vv, 0.0, dt);
      const double d = (r0 + v * s).norm();
      if (d < best.distance) {
        best.distance = d;
        best.t = t0 + s;
      }
    }
  }
  return best;
}

SeparationResult separate(const Eigen::Vector3d& start_W, double start_yaw, double t0,
                          std::vector<PlannedWaypoint>* waypoints,
                          std::span<const Trajectory> others, const MotionModel& model,
                          const SeparationConfig& config) {
  SeparationResult result;
  // A pair already closer than the separation at t0 keeps the hard floor; closer still, it must
  // not get closer than it is.
  std::vector<double> threshold(others.size());
  const double hard = std::min(config.hard_separation, config.min_separation);
  for (std::size_t j = 0; j < others.size(); ++j) {
    const double now = (others[j].at(t0) - start_W).norm();
    threshold[j] =
        now >= config.min_separation ? config.min_separation : std::min(hard, now) - 1e-3;
  }
  std::vector<PlannedWaypoint> wps = *waypoints;
  double start_hold = 0.0;
  double waited = 0.0;
  int iterations = 0;
  while (iterations++ < config.max_iterations) {
    // The start hold is a waypoint at the start, so the UAV hovers there first.
    std::vector<PlannedWaypoint> flown;
    flown.reserve(wps.size() + 1);
    if (start_hold > 0.0) flown.push_back({start_W, start_yaw, false, start_hold});
    flown.insert(flown.end(), wps.begin(), wps.end());
    const Trajectory traj = Trajectory::fromPlan(start_W, start_yaw, t0, flown, model);
    const int offset = start_hold > 0.0 ? 1 : 0;  // index shift from flown to wps

    double conflict_t = kInf;
    double min_sep = kInf;
    for (std::size_t j = 0; j < others.size(); ++j) {
      const Approach ap = closestApproach(traj, others[j], t0, threshold[j]);
      conflict_t = std::min(conflict_t, ap.first_below_t);
      min_sep = std::min(min_sep, ap.distance);
    }
    if (conflict_t == kInf) {
      if (start_hold > 0.0) wps.insert(wps.begin(), {start_W, start_yaw, false, start_hold});
      result.ok = true;
      result.waited_s = waited;
      result.dropped_waypoints = static_cast<int>(waypoints->size()) -
                                 static_cast<int>(wps.size()) + (start_hold > 0.0 ? 1 : 0);
      result.min_separation_m = min_sep;
      *waypoints = std::move(wps);
      return result;
    }
    ++result.conflicts;
    // What the UAV is doing at conflict_t: flying to knot k+1's waypoint, or hovering at it.
    const auto& knots = traj.knots();
    std::size_t k = 0;
    while (k + 1 < knots.size() && knots[k + 1].t <= conflict_t) ++k;
    const bool in_final_hover = k + 1 >= knots.size();
    // The waypoint (index into wps; -1 = the start) before the leg that leads into the
    // conflict: a hover at waypoint w conflicts through the leg that arrived there.
    int leg_to = in_final_hover ? knots[k].waypoint : knots[k + 1].waypoint;
    leg_to -= offset;
    const int wait_at = leg_to - 1;  // -1: the start
    if (in_final_hover || waited + config.wait_step > config.max_total_wait) {
      // Waiting cannot help: the plan's end lies on another UAV's way (or the wait grew too
      // long). End the plan before the leg into the conflict and search the waits again.
      if (wps.empty() || leg_to < 0) break;
      wps.resize(static_cast<std::size_t>(leg_to));
      start_hold = 0.0;
      waited = 0.0;
      for (std::size_t i = 0; i < wps.size(); ++i) wps[i].hold_s = (*waypoints)[i].hold_s;
      continue;
    }
    if (wait_at < 0) {
      start_hold += config.wait_step;
    } else {
      wps[static_cast<std::size_t>(wait_at)].hold_s += config.wait_step;
    }
    waited += config.wait_step;
  }
  result.ok = false;
  return result;
}

}  // namespace gs::planner
