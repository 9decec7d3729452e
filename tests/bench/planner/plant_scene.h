// The analytic power plant of the planning benchmarks (bench_round, bench_planning_scale): a
// scene like the paper's Scenario 1 plant at 0.3 m (hall, annex, roof unit, five flues, gantry,
// tank, pipe; 65 x 42 x 15 m), the camera poses of the first part of a mission around it, and
// copies of both side by side for sites several plants large.
#pragma once

#include "analytic_scene.h"
#include "gs/planner/common.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <thread>
#include <vector>

namespace gs::bench {

inline mapping::testing::AnalyticScene powerPlant() {
  mapping::testing::AnalyticScene s;
  using B = mapping::testing::Box;
  s.planes.push_back({Eigen::Vector3d(0, 0, 1), 0.0});
  s.boxes.push_back(B{{-22, -10, 0}, {8, 10, 12}});  // turbine hall
  s.boxes.push_back(B{{8, -14, 0}, {28, 2, 7}});     // annex
  s.boxes.push_back(B{{-10, -4, 12}, {0, 4, 14}});   // roof unit
  for (int k = 0; k < 5; ++k)                        // flues
    s.boxes.push_back(B{{-20.0 + 7 * k, 13, 0}, {-18.0 + 7 * k, 15, 15}});
  s.boxes.push_back(B{{-22, 11.5, 8}, {8, 12, 8.6}});      // gantry between hall and flues
  s.boxes.push_back(B{{8, 9.8, 2.8}, {17, 10.2, 3.2}});    // pipe
  s.spheres.push_back({Eigen::Vector3d(20, 10, 3), 3.0});  // tank
  return s;
}

// Camera poses of the first part of a mission: along the south faces of hall and annex and the
// west face of the hall, at two heights, looking at the buildings with some yaw spread.
inline std::vector<Eigen::Isometry3d> missionSoFar() {
  std::vector<Eigen::Isometry3d> poses;
  for (double z : {3.0, 8.0}) {
    for (double x = -28; x <= 8; x += 2.0) {
      for (double dyaw : {-0.5, 0.0, 0.5}) {
        const Eigen::Vector3d eye(x, -16, z);
        const Eigen::Vector3d look(std::sin(dyaw), std::cos(dyaw), 0.0);
        poses.push_back(mapping::testing::lookAt(eye, eye + look));
      }
    }
    for (double x = 8; x <= 30; x += 2.0) {
      const Eigen::Vector3d eye(x, -20, z * 0.7);
      poses.push_back(mapping::testing::lookAt(eye, eye + Eigen::Vector3d(0, 1, 0)));
    }
    for (double x = -28; x <= 10; x += 2.0) {  // north of the flues, looking south
      for (double dyaw : {-0.5, 0.0, 0.5}) {
        const Eigen::Vector3d eye(x, 19, z + 1.0);
        const Eigen::Vector3d look(std::sin(dyaw), -std::cos(dyaw), 0.0);
        poses.push_back(mapping::testing::lookAt(eye, eye + look));
      }
    }
    for (double y = -14; y <= 12; y += 2.0) {
      for (double dyaw : {-0.5, 0.5}) {
        const Eigen::Vector3d eye(-28, y, z);
        const Eigen::Vector3d look(std::cos(dyaw), std::sin(dyaw), 0.0);
        poses.push_back(mapping::testing::lookAt(eye, eye + look));
      }
    }
  }
  for (double x = -20; x <= 6; x += 2.0) {  // over the roof, looking along it
    for (double yaw : {1.5708, -1.5708, 0.0}) {
      const Eigen::Vector3d eye(x, 0, 16);
      poses.push_back(mapping::testing::lookAt(
          eye, eye + Eigen::Vector3d(std::cos(yaw), std::sin(yaw), -0.35)));
    }
  }
  return poses;
}

// The caller's threads, lent to the planner: workers take indices from a shared counter.
inline planner::ParallelFor threadsParallelFor(int threads) {
  if (threads <= 1) return {};
  return [threads](std::size_t n, const std::function<void(std::size_t)>& body) {
    std::atomic<std::size_t> next{0};
    auto work = [&] {
      for (std::size_t i = next++; i < n; i = next++) body(i);
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
  };
}

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// `copies` plants in a row along x, `spacing` [m] apart (centred on x = 0), on one ground.
inline mapping::testing::AnalyticScene plantRow(int copies, double spacing) {
  const mapping::testing::AnalyticScene one = powerPlant();
  mapping::testing::AnalyticScene row;
  row.planes = one.planes;
  for (int c = 0; c < copies; ++c) {
    const Eigen::Vector3d shift((c - 0.5 * (copies - 1)) * spacing, 0.0, 0.0);
    for (auto b : one.boxes) {
      b.lo += shift;
      b.hi += shift;
      row.boxes.push_back(b);
    }
    for (auto s : one.spheres) {
      s.c += shift;
      row.spheres.push_back(s);
    }
  }
  return row;
}

// missionSoFar() around each plant of plantRow(copies, spacing).
inline std::vector<Eigen::Isometry3d> plantRowPoses(int copies, double spacing) {
  std::vector<Eigen::Isometry3d> out;
  for (int c = 0; c < copies; ++c) {
    for (Eigen::Isometry3d T : missionSoFar()) {
      T.translation().x() += (c - 0.5 * (copies - 1)) * spacing;
      out.push_back(T);
    }
  }
  return out;
}

}  // namespace gs::bench
