#include "gs/server/mission.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <fstream>

#include "gs/protocol/validation.h"
#include "gs/server/map_config.h"

namespace gs::server {

using protocol::MissionPhase;

namespace {

// A checkpoint's per-UAV counters ({"<id>": n}); keys that are not UAV ids are skipped (the
// file is ours, but a damaged one must not throw).
void readPerUav(const nlohmann::json& map, const char* key, std::map<uint32_t, uint64_t>* out) {
  const auto it = map.find(key);
  if (it == map.end() || !it->is_object()) return;
  for (const auto& [uav, n] : it->items()) {
    if (uav.empty() || uav.size() > 9 || !n.is_number_unsigned() ||
        uav.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    (*out)[static_cast<uint32_t>(std::stoul(uav))] = n.get<uint64_t>();
  }
}

}  // namespace

Mission::Mission(MissionConfig config, EventBus* events)
    : config_(std::move(config)),
      events_(events),
      fleet_(events, static_cast<uint32_t>(std::max(1, config_.expected_uavs))),
      map_(mapperConfig(config_.scenario, config_.integration_threads),
           MapPipelineConfig{config_.frame_queue}, events),
      planning_(config_, &fleet_, &map_, events),
      clock_(MissionClockConfig::from(config_), &fleet_, events),
      view_(config_, &clock_, &fleet_, &map_, &planning_) {
  clock_.setFrameAcks([this] { return map_.ackedFrames(); });
  if (!config_.fleet_identities.empty()) fleet_.bindIdentities(config_.fleet_identities);
}

Mission::~Mission() = default;

void Mission::setFleetLink(FleetLink* link) {
  link_ = link;
  planning_.setFleetLink(link);
  clock_.setFleetLink(link);
}

protocol::Status Mission::openJournal() {
  if (!config_.journal || config_.out_dir.empty()) return std::nullopt;
  JournalConfig jc;
  jc.dir = config_.out_dir;
  jc.fsync = config_.journal_fsync == 0   ? JournalConfig::FsyncPolicy::kNever
             : config_.journal_fsync == 1 ? JournalConfig::FsyncPolicy::kEveryRecord
                                          : JournalConfig::FsyncPolicy::kGroup;
  if (!config_.resume) {
    // A new mission in this directory replaces its outputs, the journal included.
    const auto old = config_.out_dir / "journal";
    std::error_code ec;
    if (std::filesystem::exists(old, ec)) {
      spdlog::warn("{}: replacing the journal of an earlier mission (--resume continues it)",
                   old.string());
      std::filesystem::remove_all(old, ec);
      std::filesystem::remove(config_.out_dir / "checkpoint.json", ec);
      std::filesystem::remove_all(config_.out_dir / "checkpoint", ec);
    }
  }
  auto journal = FrameJournal::open(jc);  // cuts a torn tail left by a crash
  if (!journal) return journal.error();
  journal_ = std::move(journal).value();
  if (config_.resume) {
    fleet_.baselineOnAdmission();
    // The clock first, so the map and the fleet resume at the checkpoint's time.
    std::ifstream in(config_.out_dir / "checkpoint.json");
    const auto cp = nlohmann::json::parse(in, nullptr, false);
    if (cp.is_object() && cp.value("scenario", "") != config_.scenario.name) {
      return protocol::makeError("resume", "the checkpoint is of scenario '" +
                                               cp.value("scenario", "") + "', not '" +
                                               config_.scenario.name + "'");
    }
    if (cp.is_object()) {
      clock_.restore(cp.value("step", uint64_t{0}), cp.value("sim_time_s", 0.0));
    }
    if (auto e = restoreMap(cp)) return e;
  }
  map_.setJournal(journal_.get());
  return std::nullopt;
}

protocol::Status Mission::restoreMap(const nlohmann::json& cp) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto seconds = [&t0] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  uint64_t from_index = 1;
  const nlohmann::json map = cp.is_object() ? cp.value("map", nlohmann::json()) : nlohmann::json();
  if (map.is_object()) {
    MapCheckpointInfo info;
    std::string tsdf, hits;
    uint64_t step = 0;
    protocol::Status s;
    try {  // a damaged checkpoint (wrong types) is unusable, not a crash
      step = map.value("step", uint64_t{0});
      info.journal_index = map.value("journal_index", uint64_t{0});
      info.frames_integrated = map.value("frames_integrated", uint64_t{0});
      tsdf = map.value("tsdf", "");
      hits = map.value("hits", "");
    } catch (const nlohmann::json::exception& e) {
      s = protocol::makeError("checkpoint.map", e.what());
    }
    readPerUav(map, "last_seq", &info.last_seq);
    readPerUav(map, "frames_per_uav", &info.frames_per_uav);
    const auto dir = config_.out_dir / "checkpoint";
    if (!s) s = map_.restoreCheckpoint(dir / tsdf, dir / hits, info);
    if (s) {
      spdlog::warn("resume: map checkpoint unusable ({}); replaying the whole journal",
                   s->message());
    } else {
      from_index = info.journal_index + 1;
      map_checkpoint_ = map;
      spdlog::info("resume: map checkpoint of step {} ({} frames) loaded in {:.2f} s", step,
                   info.frames_integrated, seconds());
      // What the planner had given up by then (saved with the map).
      const auto memory = cp.find("planner_memory");
      if (memory != cp.end()) {
        if (auto e = planning_.restoreMemory(*memory)) {
          spdlog::warn("resume: planner memory unusable ({}); planning without it", e->message());
        } else {
          planner_memory_ = *memory;
        }
      }
    }
  }
  restoreCounters(cp);
  auto scan = replay(config_.out_dir, from_index, [this](const JournalRecord& r) {
    return map_.integrateReplayed(r.frame, r.camera, r.index);
  });
  if (!scan) return scan.error();
  const uint64_t from_checkpoint =
      from_index > 1 ? map_checkpoint_.value("frames_integrated", uint64_t{0}) : 0;
  spdlog::info(
      "resumed: {} frames in the map ({} from the map checkpoint, {} replayed from the "
      "journal) in {:.2f} s; clock at step {} ({:.1f} s)",
      map_.counts().integrated, from_checkpoint, scan->delivered, seconds(), clock_.step(),
      clock_.simTime());
  next_map_checkpoint_s_ = clock_.simTime() + config_.checkpoint_every_s;
  return std::nullopt;
}

void Mission::restoreCounters(const nlohmann::json& cp) {
  const auto it = cp.is_object() ? cp.find("counters") : cp.end();
  if (!cp.is_object() || it == cp.end() || !it->is_object()) return;
  const nlohmann::json& c = *it;
  auto count = [&](const char* key) -> uint64_t {
    const auto v = c.find(key);
    return v != c.end() && v->is_number_unsigned() ? v->get<uint64_t>() : 0;
  };
  PlanningStats stats;
  stats.replans = count("replans");
  stats.exploration_plans = count("exploration_plans");
  stats.planning_errors = count("planning_errors");
  const auto ms = c.find("planning_ms");
  if (ms != c.end() && ms->is_array() && ms->size() <= 10'000'000) {
    for (const auto& x : *ms) {
      if (x.is_number() && std::isfinite(x.get<double>()) && x.get<double>() >= 0.0) {
        stats.planning_ms.push_back(x.get<double>());
      }
    }
  }
  planning_.restoreStats(stats);
  map_.restoreCounts(count("frames_dropped"), count("frames_rejected"));
}

void Mission::writeCheckpoint(bool with_map) {
  if (!journal_) return;
  journal_->flush();
  std::string stale_tsdf, stale_hits;
  std::filesystem::path map_file;  // the map just written, for the outputs' map.gsmap
  if (with_map) {
    const auto dir = config_.out_dir / "checkpoint";
    std::error_code mk;
    std::filesystem::create_directories(dir, mk);
    const std::string tag = std::to_string(clock_.step());
    const std::string tsdf = "map-" + tag + ".gsmap", hits = "hits-" + tag + ".gshits";
    const auto t0 = std::chrono::steady_clock::now();
    auto info = map_.writeCheckpoint(dir / tsdf, dir / hits);
    if (!info) {
      spdlog::warn("map checkpoint: {}", info.error().message());
    } else {
      nlohmann::json last_seq = nlohmann::json::object(), per_uav = nlohmann::json::object();
      for (const auto& [uav, seq] : info->last_seq) last_seq[std::to_string(uav)] = seq;
      for (const auto& [uav, n] : info->frames_per_uav) per_uav[std::to_string(uav)] = n;
      if (map_checkpoint_.is_object()) {
        stale_tsdf = map_checkpoint_.value("tsdf", "");
        stale_hits = map_checkpoint_.value("hits", "");
      }
      map_file = dir / tsdf;
      planner_memory_ = planning_.memoryJson();
      map_checkpoint_ = {{"tsdf", tsdf},
                         {"hits", hits},
                         {"step", clock_.step()},
                         {"sim_time_s", clock_.simTime()},
                         {"journal_index", info->journal_index},
                         {"frames_integrated", info->frames_integrated},
                         {"last_seq", last_seq},
                         {"frames_per_uav", per_uav}};
      spdlog::debug(
          "map checkpoint at step {}: {} frames, {:.0f} ms", clock_.step(), info->frames_integrated,
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  nlohmann::json cp = {{"version", 2},
                       {"scenario", config_.scenario.name},
                       {"planner", config_.planner},
                       {"seed", config_.seed},
                       {"step", clock_.step()},
                       {"sim_time_s", clock_.simTime()},
                       {"journal_last_index", journal_->lastIndex()}};
  if (!map_checkpoint_.is_null()) cp["map"] = map_checkpoint_;
  if (!planner_memory_.is_null()) cp["planner_memory"] = planner_memory_;
  {
    const PlanningStats plans = planning_.stats();
    const FrameCounts frames = map_.counts();
    cp["counters"] = {{"replans", plans.replans},
                      {"exploration_plans", plans.exploration_plans},
                      {"planning_errors", plans.planning_errors},
                      {"planning_ms", plans.planning_ms},
                      {"frames_dropped", frames.dropped},
                      {"frames_rejected", frames.rejected}};
  }
  const auto path = config_.out_dir / "checkpoint.json";
  const auto tmp = config_.out_dir / "checkpoint.json.tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << cp.dump(2) << '\n';
    if (!out) {
      spdlog::warn("checkpoint: cannot write {}", tmp.string());
      return;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    spdlog::warn("checkpoint: {}", ec.message());
    return;
  }
  // The new checkpoint points at the new map files: the old ones can go.
  const auto dir = config_.out_dir / "checkpoint";
  if (!stale_tsdf.empty() && map_checkpoint_.is_object() &&
      stale_tsdf != map_checkpoint_.value("tsdf", "")) {
    std::filesystem::remove(dir / stale_tsdf, ec);
    std::filesystem::remove(dir / stale_hits, ec);
  }
  if (with_map) {
    if (auto e = writeOutputs(config_.out_dir, /*with_octomap=*/false, map_file)) {
      spdlog::warn("outputs: {}", e->message());
    }
  }
}

// ---------------------------------------------------------------- inputs

void Mission::onHello(const protocol::UavHello& hello, const std::string& sender) {
  fleet_.hello(hello, sender);
}

protocol::Status Mission::onFrame(protocol::DepthFrame frame, const std::string& sender) {
  map_.countReceived();
  protocol::CameraModel camera;
  if (auto e = fleet_.acceptFrame(frame, &camera, sender)) {
    map_.countRejected();
    return e;
  }
  // Lockstep: a running step's frames wait until the step is complete (MapPipeline).
  const bool hold =
      config_.clock == ClockMode::kLockstep && clock_.phase() == MissionPhase::kRunning;
  return map_.submit(std::move(frame), camera, hold);
}

void Mission::onState(const protocol::UavState& state, const std::string& sender) {
  fleet_.state(state, sender);
}

void Mission::onStepDone(const protocol::StepDone& done, const std::string& sender) {
  fleet_.stepDone(done, sender);
}

void Mission::onUavGone(uint32_t uav_id) {
  // After the end, UAV processes leaving is how a mission finishes, not a loss.
  if (clock_.ended()) {
    fleet_.markDone(uav_id);
  } else {
    fleet_.markLost(uav_id, "liveliness lease expired");
  }
}

void Mission::onRejected(const std::string& topic, const protocol::Error& error) {
  spdlog::warn("{} sample refused: {}", topic, error.message());
  if (events_) {
    events_->publish("rejected",
                     {{"topic", topic}, {"field", error.field}, {"reason", error.reason}});
  }
  if (topic == "DepthFrame") {
    map_.countReceived();
    map_.countRejected();
  }
}

std::optional<ApiError> Mission::stopMission() {
  if (clock_.ended()) return ApiError{409, "state", "mission already ended"};
  requestStop("stopped over REST");
  return std::nullopt;
}

std::optional<ApiError> Mission::uploadCamera(int uav_id, protocol::CameraModel* camera) const {
  if (uav_id < 0) return ApiError{400, "id", "UAV id must be a non-negative integer"};
  return fleet_.read([&](const UavRegistry& registry) -> std::optional<ApiError> {
    const auto* r = registry.find(static_cast<uint32_t>(uav_id));
    if (!r) return ApiError{404, "id", "no UAV " + std::to_string(uav_id)};
    if (r->lost) return ApiError{409, "id", "UAV " + std::to_string(uav_id) + " is lost"};
    *camera = r->camera;
    return std::nullopt;
  });
}

std::optional<ApiError> Mission::submitFrame(protocol::DepthFrame frame, nlohmann::json* summary) {
  const uint32_t uav = frame.uav_id;
  const uint64_t seq = frame.seq;
  if (auto e = onFrame(std::move(frame))) {
    return ApiError{e->field == "queue" ? 503 : 400, e->field, e->reason};
  }
  *summary = {{"uav", uav}, {"seq", seq}, {"queued", true}};
  return std::nullopt;
}

// ---------------------------------------------------------------- the mission

MissionPhase Mission::run() {
  view_.startWallClock();
  MissionSteps steps;
  steps.settle = [this] {
    map_.releaseHeld();
    map_.waitIdle();
  };
  steps.record = [this](double t) { view_.recordPoses(t); };
  steps.plan = [this](double t) -> std::optional<MissionEnd> {
    const bool done = planning_.step(t);
    if (config_.resume && !first_plan_logged_ && planning_.stats().replans > 0) {
      first_plan_logged_ = true;
      spdlog::info(
          "resume: first plan {:.2f} s after the station started",
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count());
    }
    if (!done) return std::nullopt;
    // Complete only if the fleet built a map: a fleet that saw no surface is not done.
    const size_t triangles =
        map_.read([](const mapping::Mapper& m) { return m.mesh().extract().triangles.size(); });
    if (triangles == 0) {
      return MissionEnd{MissionPhase::kAborted,
                        "no surface found: " + std::to_string(map_.counts().integrated) +
                            " frames integrated; the fleet explored every reachable frontier "
                            "of the bounds and saw no surface"};
    }
    // What is left unseen is part of the outcome: a fleet that could reach no more of the
    // structure is done, but not with all of it.
    const PlanningStats ps = planning_.stats();
    return MissionEnd{MissionPhase::kComplete,
                      ps.ises_unreachable == 0
                          ? std::string("no reachable ISE left")
                          : "no reachable ISE left; " + std::to_string(ps.ises_unreachable) +
                                " ISEs unreachable (" + std::to_string(ps.ises_no_pose) +
                                " no pose, " + std::to_string(ps.ises_no_path) + " no path, " +
                                std::to_string(ps.ises_given_up) + " given up)"};
  };
  steps.charged = [this](double t, double hold_s) { planning_.delayAll(t, hold_s); };
  steps.after = [this](uint64_t step) {
    if (step % 25 == 0) {
      publishMissionState();
      const bool with_map =
          config_.checkpoint_every_s > 0 && clock_.simTime() >= next_map_checkpoint_s_;
      if (with_map) next_map_checkpoint_s_ = clock_.simTime() + config_.checkpoint_every_s;
      writeCheckpoint(with_map);
    }
    view_.maybeWriteMeshSnapshot(clock_.simTime());
  };
  clock_.run(steps);
  map_.releaseHeld();
  map_.waitIdle();
  publishMissionState();
  if (!config_.out_dir.empty()) {
    if (auto e = writeOutputs(config_.out_dir)) {
      spdlog::error("writing outputs to {} failed: {}", config_.out_dir.string(), e->message());
    } else {
      spdlog::info("outputs written to {}", config_.out_dir.string());
    }
  }
  return phase();
}

void Mission::publishMissionState() {
  const auto row = view_.recordTimeline(clock_.simTime());
  protocol::MissionState ms;
  ms.phase = clock_.phase();
  ms.sim_time_ns = protocol::secondsToNs(row.t);
  ms.frames_integrated = row.frames;
  ms.ises_left = static_cast<uint32_t>(row.ises);
  if (link_) link_->sendMissionState(ms);
  if (events_) {
    events_->publish("status", view_.status());
    events_->publish("uavs", view_.uavs());
  }
}

}  // namespace gs::server
