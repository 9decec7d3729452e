// MissionPlanner: the planner's facade for the ground station. One call runs a whole planning
// round on the current map — ISEs → viewpoints → aggregation → gain → roadmap → clusters →
// cluster graph → allocation (TSGA or NNB) → per-UAV waypoint paths — for the UAVs that need
// a plan, keeping clear of the clusters the other UAVs are still flying to.
// It keeps the roadmap between rounds; it does no I/O and owns no threads.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "gs/mapping/mapper.h"
#include "gs/planner/allocation/cluster_graph.h"
#include "gs/planner/allocation/replan_policy.h"
#include "gs/planner/common.h"
#include "gs/planner/round.h"

namespace gs::planner {

struct MissionPlannerConfig {
  // The stages' own parameters (paper Table I and IV-B/C), each default declared once, by the
  // stage it configures.
  ViewpointConfig viewpoints;  // δ_pose, aggregation (ε, θ), frontier shift, the camera's FOV/range
  ClusteringConfig clustering;      // d_v, d_v_max
  allocation::ReplanConfig replan;  // replan fraction
  LayerMapView::Config map_view;    // collision radius, unknown clearance, min altitude, bounds
  double lambda_tc = allocation::ClusterGraph{}.lambda_tc;  // the utility's weights (ClusterGraph)
  double lambda_ic = allocation::ClusterGraph{}.lambda_ic;
  std::string algorithm = "tsga";  // tsga | nnb
  uint64_t seed = 1;
  // An ISE still incomplete after this many finished visits of plans scheduled to see it is
  // given up (counted with C_rem): sensor noise or grazing views can keep a voxel an ISE
  // however often it is looked at, and chasing it would never end the mission.
  int max_visits_per_ise = 1;
  // Clusters of its tour a UAV is sent (0 = the whole tour, as in the paper). The allocation
  // still weighs every cluster; sending only the head of each tour keeps a UAV that replans
  // alone from holding every free cluster, and plans fresh as the map grows.
  int horizon_clusters = 0;
  // Which of its allocated clusters a UAV flies first: "tour" (the maxATSP order, as in the
  // paper) or "best" (the one of highest utility f from where it is; the rest keep the tour's
  // order). With horizon_clusters 1 the allocation decides which clusters are a UAV's and
  // "best" which one it flies.
  std::string first_cluster = "tour";
  // A cluster member is flown only if it adds at least this many ISEs to what the members
  // before it see (coveringMembers; 1 = every ISE of the cluster covered).
  int min_member_ises = 1;
  // TSGA allocates over every UAV, also those keeping their plans, and uses the tours of the
  // UAVs that asked (false: over the asking UAVs only).
  bool fleet_allocation = true;
  // A UAV that has looked around where it is and still reaches no valid pose moves this far
  // beyond its blind ball (collision radius + min range) through known free space and looks
  // around again, at most max_relocations times between plans that give it a cluster.
  double relocation_step = 2.0;  // [m]
  int max_relocations = 6;
  // A fleet that has seen no surface yet has no ISEs to plan for. It explores instead: each
  // asking UAV flies to the nearest reachable volumetric frontier (exploration/frontiers.h)
  // not yet visited and looks around there, until a surface appears; when no frontier is
  // reachable the bounds are known and nothing is left (the station ends "no surface found").
  bool explore_without_surface = true;
  double frontier_cell = 2.0;  // [m] FrontierConfig::cell_size
  // Surface seen and no reachable ISE left, but some have no pose in the free space known so
  // far: each asking UAV first explores a frontier within camera range of them, at most this
  // many times between plans that give it a cluster (0: end at once, as the paper does).
  int max_unposed_explorations = 3;
  // RoundConfig::reuse_between_rounds (false only to measure what reuse saves: same plans).
  bool reuse_between_rounds = true;
};

struct PlannedWaypoint {
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  bool capture = false;  // a viewpoint: take a depth frame on arrival
  double hold_s = 0.0;   // [s] hover on arrival (after sensing): a separation wait (separation.h)
};

struct UavPlanningInput {
  uint32_t id = 0;
  Pose4 pose;
  bool needs_plan = false;     // false: keeps its plan; its scheduled ISEs are held
  bool finished_plan = false;  // reached the end of its previous plan (a visit happened)
  std::vector<mapping::GlobalVoxelIndex> scheduled_ises;  // of its current plan
};

// Where another UAV will stay a while (issue 20): the hover at the end of the plan it keeps
// flying, or where a lost UAV was last seen (it may have come down there). Every leg of a new
// plan is routed around it by `radius`, the separation the station keeps between UAVs, so
// that the separation check need not cut the plan short where it passes; a UAV already
// nearer may move away but not closer. Only a leg that would pass inside is re-searched with
// these spheres, so plans that pass nowhere near are the same as without them.
struct KeepOut {
  uint32_t uav_id = 0;  // whose: a UAV's own keep-out does not apply to it
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  double radius = 0.0;   // [m] centre to centre
  bool lasting = false;  // a lost UAV: what only a pose inside sees is given up, not waited for
};

struct UavPath {
  uint32_t id = 0;
  std::vector<PlannedWaypoint> waypoints;
  std::vector<int> clusters;                              // in visiting order
  std::vector<mapping::GlobalVoxelIndex> scheduled_ises;  // ISEs its viewpoints should see
  double utility = 0.0;
  double length_m = 0.0;
  int allocated_clusters = 0;   // what the allocator gave, before path expansion
  int reachable_clusters = 0;   // clusters with a finite roadmap distance from this UAV
  bool blocked = false;         // a leg had no collision-free path (e.g. another UAV in the way)
  bool recovery_sweep = false;  // nothing reachable: a yaw sweep on the spot instead
  bool exploring = false;       // no surface seen yet: to a frontier, looking around there
};

// What a round decided, as plain data for the REST API and the dashboard.
struct ViewpointInfo {
  Pose4 pose;
  int cluster = -1;
  int ises_seen = 0;
};
struct ClusterInfo {
  int id = 0;
  double gain = 0.0;
  std::vector<int> viewpoints;  // indices into FleetPlan::viewpoints
  int uav = -1;                 // assigned UAV id this round, -1 = none
};

struct FleetPlan {
  // Not ok: the round failed (the message says why) and nothing else here holds; the UAVs keep
  // the plans they have.
  Status status;
  std::vector<UavPath> paths;  // one per UAV that needed a plan (possibly empty paths)
  std::vector<ViewpointInfo> viewpoints;
  std::vector<ClusterInfo> clusters;
  std::size_t ises = 0;
  std::size_t ises_unreachable = 0;  // C_rem: the sum of the three below
  std::size_t ises_no_pose = 0;      // no valid viewpoint pose in free known space
  std::size_t ises_unreached = 0;    // valid poses, but no roadmap path from any UAV
  std::size_t ises_held = 0;         // scheduled by UAVs that kept their plans
  std::size_t ises_given_up = 0;     // visited max_visits_per_ise times, or a pose seeing it
                                     // had no path from its cluster's previous pose 3 times
  bool nothing_left = false;         // no reachable ISE outside the held ones (and, with no
                                     // surface seen, no reachable frontier)
  std::size_t frontiers = 0;         // frontier targets this round (exploring only)
  double ms_total = 0.0;
  std::vector<std::pair<std::string, double>> ms_by_stage;
};

// The members of `cluster` a UAV flies to when it enters at member `entry` (indices into
// cluster.viewpoints, entry first): then greedily the member seeing most of C_u not yet seen
// (ties: the lowest index), until C_u is seen. `visible` holds C_q per round viewpoint. Poses
// within d_v of each other see nearly the same ISEs; flying to each would only repeat frames,
// and g(u) is the same with the covering subset. A member is added only while it sees at least
// `min_new_ises` of them not yet seen (1: until C_u is covered, the paper's cluster).
std::vector<int> coveringMembers(const Cluster& cluster,
                                 const std::vector<std::vector<std::uint32_t>>& visible, int entry,
                                 int min_new_ises = 1);

// What rounds remember of earlier rounds: visits and dead ends per ISE, refused plans, frontier
// cells flown to and spots looked around at. The station saves it with its checkpoint so that a
// resumed mission does not chase again what it had given up. Lists sorted by Index3Less.
struct PlannerMemory {
  std::vector<std::pair<mapping::GlobalVoxelIndex, int>> visits, dead_ends, refusals;
  std::vector<mapping::Index3> explored, swept;
};

// Checks a config before use: the algorithm and first-cluster names, the ranges of the shift,
// the member threshold and the replan fraction, and the stages' own configs. The error names
// the field.
Status validate(const MissionPlannerConfig& config);

class MissionPlanner {
 public:
  // With an invalid config (validate) status() says why and every plan() returns that error.
  explicit MissionPlanner(const MissionPlannerConfig& config, ParallelFor parallel_for = {});
  ~MissionPlanner();
  MissionPlanner(const MissionPlanner&) = delete;
  MissionPlanner& operator=(const MissionPlanner&) = delete;

  // The map changed in these blocks since the last round (the roadmap re-validates lazily
  // only what they touch). Call before plan().
  void mapChanged(std::span<const mapping::BlockIndex> blocks);

  // Runs one round on `map` (read only, must not change during the call). The same Mapper
  // must be passed every round: the roadmap reads it between rounds. Never throws: a round that
  // fails (a stage's error, or a broken precondition inside the allocation or TSP libraries,
  // which throw std::invalid_argument) returns FleetPlan::status not ok.
  FleetPlan plan(const mapping::Mapper& map, const std::vector<UavPlanningInput>& uavs,
                 std::span<const KeepOut> keep_out = {});
  const Status& status() const { return status_; }

  // The station could not send a plan of a round (the separation check found no way to keep
  // it apart from a UAV that will not move: the station calls this only while one is lost).
  // Its ISEs count a refusal each; an ISE whose plans were refused kMaxRefusals times is given
  // up (C_rem), so that a viewpoint a lost UAV hovers beside is not planned, and refused,
  // forever.
  void planRefused(const std::vector<mapping::GlobalVoxelIndex>& scheduled);
  static constexpr int kMaxRefusals = 10;

  // Replanning policy (paper end of IV-C): true when at least replan_fraction of the ISEs a
  // plan was scheduled to see are done (no longer ISEs).
  bool shouldReplan(const std::vector<mapping::GlobalVoxelIndex>& scheduled,
                    const mapping::IseTracker& ises) const;

  const MissionPlannerConfig& config() const { return config_; }

  PlannerMemory memory() const;
  void restoreMemory(const PlannerMemory& memory);  // replaces what the rounds remember

 private:
  struct State;
  FleetPlan planRound(const mapping::Mapper& map, const std::vector<UavPlanningInput>& uavs,
                      std::span<const KeepOut> keep_out);
  MissionPlannerConfig config_;
  Status status_;
  ParallelFor parallel_for_;
  std::unique_ptr<State> state_;
};

}  // namespace gs::planner
