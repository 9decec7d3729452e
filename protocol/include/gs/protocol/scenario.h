#pragma once
// The mission / scenario file (YAML): scene, bounds, map, camera, UAV and planner parameters
// and UAV start poses. Read by gsd, uav-sim and mission alike, so it is part of the protocol.
// Every key, unit and default is documented in sim_clients/scenarios/README.md.
// Units: metres, seconds, degrees (angles are converted to radians only where noted).

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "gs/protocol/messages.h"
#include "gs/protocol/result.h"

namespace gs::protocol {

struct SceneSpec {
  std::string builtin;                 // name of a procedural scene, or empty
  std::string mesh;                    // mesh file (Assimp), relative or absolute, or empty
  double scale = 1.0;                  // uniform scale applied to the mesh
  std::optional<Eigen::Vector3d> fit;  // fit the mesh's bounding box into this box (m)
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // applied after scale/fit (m)
  char up = 'z';                                          // the file's up axis: 'x', 'y' or 'z'
  bool center_xy = false;       // move the bbox centre to x = y = 0 before translation
  bool ground_to_zero = false;  // move the bbox floor to z = 0 before translation
};

struct BoundsSpec {
  Eigen::Vector3d min = Eigen::Vector3d(-10, -10, 0);
  Eigen::Vector3d max = Eigen::Vector3d(10, 10, 10);
};

struct MapSpec {
  double voxel = 0.3;               // r_v (m)
  double w_th = 0.3;                // W_th: weight above which a voxel is known
  int truncation_voxels = 4;        // truncation distance in voxels
  double max_weight = 1e4;          // weights saturate here
  std::string integration = "ray";  // "ray" (ray casting) or "projective"
  // Collision checks also take obstacles from hit evidence (mapping/hit_layer.h), which keeps
  // surfaces thinner than a voxel; false: from the TSDF alone (comparisons only).
  bool hit_obstacles = true;
};

struct CameraSpec {
  int width = 752;
  int height = 434;
  double fx = 376.0;
  double fy = 376.0;
  double cx = -1.0;  // < 0: image centre ((width - 1) / 2)
  double cy = -1.0;
  double min_range = 1.6;  // m; depth outside [min, max] is 0 (no return)
  double max_range = 8.0;
  double fov_h_deg = 90.0;  // informative: checked against fx / width
  double fov_v_deg = 60.0;
  double e_d = 0.1;        // disparity error (px)
  double baseline = 0.11;  // stereo baseline B (m)
  bool noise = true;
  bool smoothing = true;  // 3x3 smoothing of the noisy depth map
};

struct UavSpec {
  double speed = 0.5;             // nominal speed (m/s)
  double collision_radius = 1.0;  // m
  double sensing_time = 1.0;      // s per capture
  double yaw_rate_deg = 45.0;     // deg/s
  double min_altitude = 0.5;      // m above z = bounds.min.z for any planned pose
  double capture_every_m = 0.0;   // extra captures along paths every D m (0 = off)
  // Clearance poses and paths keep from unknown space (m); unset: collision_radius, as from
  // surface (cautious navigation). Less is an experiment: 0 flies through unknown space
  // (optimistic navigation), and a UAV may then fly into surface nobody has seen.
  std::optional<double> unknown_clearance;
  double unknownClearance() const { return unknown_clearance.value_or(collision_radius); }
  // UAVs kept apart in time: every new plan keeps 2 × collision_radius + separation_margin
  // (m) from the other UAVs' predicted trajectories (server/fleet_separation.h). false: only
  // a new path's first leg avoids the others' current positions (comparisons only).
  bool separation = true;
  double separation_margin = 0.5;
  double minSeparation() const { return 2.0 * collision_radius + separation_margin; }
};

struct PlannerSpec {
  double delta_pose = 4.7;              // m
  double d_v = 2.0;                     // m
  double d_v_max = 5.0;                 // m
  double lambda_tc = 0.3;               // inter-cluster penalty (1/m)
  double lambda_ic = 0.03;              // intra-cluster penalty (1/m)
  double replan_fraction = 0.5;         // replan when this share of scheduled ISEs is done
  double aggregation_eps = 0.5;         // m: poses closer than this may merge
  double aggregation_angle_deg = 20.0;  // and whose directions differ by less than this
  std::string algorithm = "tsga";       // tsga | nnb
  int horizon_clusters = 1;             // clusters of its tour sent to a UAV; 0 = the whole tour
  int max_visits_per_ise = 1;           // finished visits after which a still-open ISE is given up
  bool fleet_allocation = true;         // TSGA allocates over every UAV, not only those asking
  std::string first_cluster = "best";   // best | tour: which allocated cluster a UAV flies first
  double frontier_shift = 0.0;          // aim viewpoints past their ISE (× image half-height)
  int min_member_ises = 1;              // a cluster member is flown if it adds this many ISEs
  bool explore = true;                  // no surface seen yet: fly to volumetric frontiers
};

struct UavStartSpec {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw_deg = 0.0;
};

struct Scenario {
  std::string name;
  SceneSpec scene;
  BoundsSpec bounds;
  MapSpec map;
  CameraSpec camera;
  UavSpec uav;
  PlannerSpec planner;
  std::vector<UavStartSpec> uavs;
  double timeout_s = 7200.0;       // sim-time limit of a mission
  std::filesystem::path file_dir;  // folder of the YAML file (for relative mesh paths)

  double cxOrCentre() const { return camera.cx >= 0 ? camera.cx : (camera.width - 1) / 2.0; }
  double cyOrCentre() const { return camera.cy >= 0 ? camera.cy : (camera.height - 1) / 2.0; }
};

// Parses YAML text; `file_dir` resolves relative mesh paths. Unknown keys are errors (a typo
// must not silently fall back to a default); every error names its key path.
Result<Scenario> parseScenario(const std::string& yaml_text,
                               const std::filesystem::path& file_dir = {});
Result<Scenario> loadScenario(const std::filesystem::path& file);
// The camera every UAV of the scenario carries: its intrinsics and ranges, mounted looking
// forward (forwardCameraMount).
CameraModel scenarioCamera(const Scenario& s);

// Semantic checks (ranges, bounds non-empty, starts inside bounds, ...). parseScenario runs it.
Status validateScenario(const Scenario& s);

// Resolves scene.mesh: absolute as is; relative against `scene_dir` (flag), then the
// GS_SCENE_DIR environment variable, then the scenario file's folder. Error if not found.
Result<std::filesystem::path> resolveMeshPath(const Scenario& s,
                                              const std::filesystem::path& scene_dir = {});

}  // namespace gs::protocol
