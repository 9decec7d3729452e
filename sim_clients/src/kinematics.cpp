#include "gs/sim/kinematics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gs::sim {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// Floating-point slack when a phase is considered finished.
constexpr double kEps = 1e-12;
}  // namespace

double angleDifference(double a, double b) {
  double d = std::remainder(a - b, 2.0 * std::numbers::pi);
  if (d <= -std::numbers::pi) d += 2.0 * std::numbers::pi;
  return d;
}

KinematicsConfig kinematicsConfig(const protocol::Scenario& s) {
  KinematicsConfig c;
  c.speed = s.uav.speed;
  c.yaw_rate = s.uav.yaw_rate_deg * std::numbers::pi / 180.0;
  c.sensing_time = s.uav.sensing_time;
  c.capture_every_m = s.uav.capture_every_m;
  return c;
}

UavKinematics::UavKinematics(KinematicsConfig config, UavPose start, double start_time)
    : config_(config), pose_(start), time_(start_time) {
  // Guard against a zero or negative rate, which would make a leg last forever.
  config_.speed = std::max(config_.speed, 1e-6);
  config_.yaw_rate = std::max(config_.yaw_rate, 1e-6);
  config_.sensing_time = std::max(config_.sensing_time, 0.0);
}

void UavKinematics::setPath(std::vector<Waypoint> path) {
  path_ = std::move(path);
  next_ = 0;
  sensing_ = false;
  sense_left_ = 0.0;
}

double UavKinematics::phaseRemaining() const {
  if (idle()) return kInf;
  if (sensing_) return sense_left_;
  const Waypoint& w = path_[next_];
  const double dist = (w.position - pose_.position).norm();
  const double dyaw = std::abs(angleDifference(w.yaw, pose_.yaw));
  return std::max(dist / config_.speed, dyaw / config_.yaw_rate);
}

void UavKinematics::advanceMove(double tau) {
  const Waypoint& w = path_[next_];
  const Eigen::Vector3d delta = w.position - pose_.position;
  const double dist = delta.norm();
  const double step = std::min(dist, config_.speed * tau);
  if (dist > 0.0) {
    pose_.position =
        step >= dist ? w.position : Eigen::Vector3d(pose_.position + delta * (step / dist));
  }
  distance_ += step;
  since_capture_m_ += step;
  const double dyaw = angleDifference(w.yaw, pose_.yaw);
  const double turn = std::min(std::abs(dyaw), config_.yaw_rate * tau);
  pose_.yaw = turn >= std::abs(dyaw) ? w.yaw : pose_.yaw + std::copysign(turn, dyaw);
}

std::vector<CaptureEvent> UavKinematics::step(double dt) {
  std::vector<CaptureEvent> events;
  double left = std::max(dt, 0.0);
  while (left > 0.0 && !idle()) {
    if (sensing_) {
      const double tau = std::min(left, sense_left_);
      sense_left_ -= tau;
      time_ += tau;
      left -= tau;
      if (sense_left_ <= kEps) {
        sensing_ = false;
        ++next_;
      }
      continue;
    }
    const Waypoint& w = path_[next_];
    const double remaining = phaseRemaining();
    double tau = std::min(left, remaining);
    bool en_route_capture = false;
    const double dist = (w.position - pose_.position).norm();
    if (config_.capture_every_m > 0.0 && dist > 0.0) {
      const double to_capture = config_.capture_every_m - since_capture_m_;
      const double t_capture = std::max(to_capture, 0.0) / config_.speed;
      if (to_capture < dist && t_capture <= tau) {
        tau = t_capture;
        en_route_capture = true;
      }
    }
    advanceMove(tau);
    time_ += tau;
    left -= tau;
    if (en_route_capture) {
      since_capture_m_ = 0.0;
      events.push_back({time_, pose_, next_, true});
      continue;
    }
    if (tau >= remaining - kEps) {
      pose_.position = w.position;
      pose_.yaw = w.yaw;
      // Sensing and the hold are one hover phase.
      const double hold = std::isfinite(w.hold_s) ? std::max(w.hold_s, 0.0) : 0.0;
      if (w.capture) {
        events.push_back({time_, pose_, next_, false});
        since_capture_m_ = 0.0;
      }
      sense_left_ = (w.capture ? config_.sensing_time : 0.0) + hold;
      sensing_ = sense_left_ > 0.0;
      if (!sensing_) ++next_;
    }
  }
  // Idle time still passes on the mission clock.
  time_ += left;
  return events;
}

std::vector<CaptureEvent> UavKinematics::runToEnd(double max_duration) {
  std::vector<CaptureEvent> events;
  const double stop = time_ + max_duration;
  while (!idle() && time_ < stop) {
    double total = sensing_ ? sense_left_ : phaseRemaining();
    total = std::min(total, stop - time_);
    auto e = step(total);
    events.insert(events.end(), e.begin(), e.end());
  }
  return events;
}

}  // namespace gs::sim
