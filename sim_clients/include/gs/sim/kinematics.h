#pragma once
// 4-DoF UAV kinematics on the sim clock: straight legs between waypoints at nominal speed,
// yaw turning toward each waypoint's yaw at a limited rate while flying, a fixed sensing time
// (hovering) per capture waypoint, then the waypoint's hold (a wait the station asks for). Time
// only moves when step() is called: no sleeping, no wall clock.
//
// Timing of one leg: max(length / speed, |yaw change| / yaw_rate); then, for a capture
// waypoint, a capture event at arrival followed by sensing_time of hover; then hold_s of hover
// (planner/deconfliction.h predicts exactly this timing). Optional extra
// captures every D metres of flight are taken on the move, without stopping.

#include <cstddef>
#include <limits>
#include <vector>

#include "gs/protocol/scenario.h"
#include "gs/sim/frames.h"

namespace gs::sim {

struct Waypoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, world
  double yaw = 0.0;                                    // rad
  bool capture = false;
  double hold_s = 0.0;  // s of hover on arrival, after the sensing time of a capture
};

struct KinematicsConfig {
  double speed = 0.5;             // m/s
  double yaw_rate = 0.785398163;  // rad/s (45 deg/s)
  double sensing_time = 1.0;      // s of hover per capture waypoint
  double capture_every_m = 0.0;   // extra captures on the move every D m (0 = off)
};

KinematicsConfig kinematicsConfig(const protocol::Scenario& scenario);

struct CaptureEvent {
  double time = 0.0;  // sim time of the capture (s)
  UavPose pose;
  std::size_t waypoint = 0;  // index in the current path of the waypoint being flown to
  bool en_route = false;     // an every-D-metres capture rather than a capture waypoint
};

class UavKinematics {
 public:
  UavKinematics(KinematicsConfig config, UavPose start, double start_time = 0.0);

  // Replaces whatever is left of the current path; flight continues from the current pose.
  void setPath(std::vector<Waypoint> path);
  // Advances the sim clock by exactly dt (>= 0) and returns the captures taken in it.
  std::vector<CaptureEvent> step(double dt);
  // Advances until the path is done (or `max_duration` elapsed); the clock stops at the end.
  std::vector<CaptureEvent> runToEnd(double max_duration = std::numeric_limits<double>::infinity());

  const UavPose& pose() const { return pose_; }
  double distanceFlown() const { return distance_; }
  double simTime() const { return time_; }
  bool idle() const { return next_ >= path_.size(); }
  std::size_t nextWaypoint() const { return next_; }
  std::size_t pathSize() const { return path_.size(); }
  const KinematicsConfig& config() const { return config_; }

 private:
  // Remaining time of the current phase (move or sense); infinity when idle.
  double phaseRemaining() const;
  void advanceMove(double tau);

  KinematicsConfig config_;
  UavPose pose_;
  double time_ = 0.0;
  double distance_ = 0.0;
  double since_capture_m_ = 0.0;
  std::vector<Waypoint> path_;
  std::size_t next_ = 0;
  bool sensing_ = false;
  double sense_left_ = 0.0;
};

// Signed shortest angle a - b in (-pi, pi].
double angleDifference(double a, double b);

}  // namespace gs::sim
