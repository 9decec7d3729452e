#pragma once
// MissionView: what the mission tells people and tools — status, fleet, ISEs, the newest
// planning round, metrics (JSON, Prometheus text), map exports and the files a finished
// mission leaves in --out (DESIGN.md "Inside the station"). It reads the other parts through
// their locks and never changes them; the only state it owns is the mission's history (flown
// poses for paths.csv, the convergence timeline), which it records when told.

#include <chrono>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gs/protocol/result.h"
#include "gs/server/fleet_registry.h"
#include "gs/server/map_pipeline.h"
#include "gs/server/mission_clock.h"
#include "gs/server/mission_config.h"
#include "gs/server/planning_step.h"

namespace gs::server {

struct PathSample {
  uint32_t uav = 0;
  double t = 0, x = 0, y = 0, z = 0, yaw = 0;
};

// How the mission converges: one row every few sim seconds (timeline.csv).
struct TimelineSample {
  double t = 0;
  size_t ises = 0, ises_unreachable = 0;
  uint64_t frames = 0, replans = 0;
  double path_length_m = 0;
};

class MissionView {
 public:
  MissionView(const MissionConfig& config, const MissionClock* clock, const FleetRegistry* fleet,
              const MapPipeline* map, const PlanningStep* planning);

  void startWallClock() { wall_start_ = std::chrono::steady_clock::now(); }

  // ---- history ----
  void recordPoses(double sim_time_s);               // every UAV with a reported pose
  TimelineSample recordTimeline(double sim_time_s);  // returns the row it added

  // ---- views (any thread) ----
  nlohmann::json status() const;
  nlohmann::json uavs() const;
  std::optional<nlohmann::json> uav(int id) const;
  nlohmann::json ises() const;
  nlohmann::json viewpoints() const;
  nlohmann::json clusters() const;
  nlohmann::json plan() const;
  nlohmann::json metrics() const;
  std::string prometheusMetrics() const;
  std::string meshPly() const;
  mapping::Mesh mesh() const;  // the reconstructed surface so far (world frame)
  // Every registered UAV that reported a state: its id, newest pose and that pose's stamp.
  struct UavPose {
    uint32_t id = 0;
    protocol::Pose T_W_B;
    int64_t stamp_ns = 0;
  };
  std::vector<UavPose> uavPoses() const;
  double voxelSize() const;
  std::string octomapBt() const;
  std::string mapSnapshot() const;

  // ---- files ----
  // Every mesh_every_s of sim time, the mesh so far to out_dir/meshes/mesh_tNNNNNN.ply.
  void maybeWriteMeshSnapshot(double sim_time_s);
  // mesh.ply, map.gsmap, map.bt, metrics.json, timeline.csv and paths.csv in `dir`. The
  // refresh at a map checkpoint (`with_octomap` false) leaves map.bt for the end: the OctoMap
  // export was a third of a checkpoint's time, and map.gsmap holds the same map. With
  // `map_file` (the checkpoint's map file, just written from the same map) map.gsmap is a hard
  // link to it rather than the map serialized a second time.
  protocol::Status writeOutputs(const std::filesystem::path& dir, bool with_octomap = true,
                                const std::filesystem::path& map_file = {}) const;

 private:
  const MissionConfig& config_;
  const MissionClock* clock_;
  const FleetRegistry* fleet_;
  const MapPipeline* map_;
  const PlanningStep* planning_;
  std::chrono::steady_clock::time_point wall_start_ = std::chrono::steady_clock::now();

  mutable std::mutex history_mutex_;
  std::vector<PathSample> samples_;
  std::vector<TimelineSample> timeline_;
  double next_mesh_snapshot_s_ = 0.0;
};

}  // namespace gs::server
