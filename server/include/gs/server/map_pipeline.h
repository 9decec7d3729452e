#pragma once
// MapPipeline: the station's map and the way frames get into it (DESIGN.md "Inside the
// station"). A bounded queue feeds one integration worker that owns every write to the
// `Mapper` (TSDF, hit evidence, ISEs, mesh); readers take a shared lock through read(), and
// so does the planning round through update(), which also hands over the blocks changed since
// the last round (what incremental planning works from): REST and the other readers never wait
// for a round, only integration does (it writes, and a round must see one consistent map).
//
// Lockstep missions hold a step's frames until the step is complete (holdFrames), then
// integrate them in (UAV, sequence) order: arrival order across UAVs depends on the network,
// and integration order decides the exact floating-point map.
//
// Thread-safe. Knows nothing of the fleet, the clock or the transport.

#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <thread>
#include <vector>

#include "gs/mapping/mapper.h"
#include "gs/protocol/messages.h"
#include "gs/protocol/result.h"
#include "gs/server/event_bus.h"

namespace gs::server {

class FrameJournal;

struct MapPipelineConfig {
  size_t queue_capacity = 64;  // frames waiting (queued + held); beyond: dropped
  // Crash safety (issue 22): every frame is journaled just before it is integrated, in
  // integration order, so replaying the journal rebuilds the map bit for bit. Not owned; null
  // = no journal.
  FrameJournal* journal = nullptr;
};

// What a map checkpoint covers: every journal record up to journal_index is in it (and none
// after), with the newest sequence number integrated per UAV.
struct MapCheckpointInfo {
  uint64_t journal_index = 0;
  uint64_t frames_integrated = 0;
  std::map<uint32_t, uint64_t> last_seq;
  std::map<uint32_t, uint64_t> frames_per_uav;  // integrated, per UAV
};

// Frame accounting across the station (received counts every frame offered, valid or not).
struct FrameCounts {
  uint64_t received = 0, integrated = 0, dropped = 0, rejected = 0;
};

class MapPipeline {
 public:
  MapPipeline(const mapping::MapperConfig& mapper_config, MapPipelineConfig config,
              EventBus* events);
  ~MapPipeline();
  MapPipeline(const MapPipeline&) = delete;
  MapPipeline& operator=(const MapPipeline&) = delete;

  // Queues a validated frame for integration (or holds it, see releaseHeld). Error "queue"
  // when the queue is full: the frame is dropped and nothing else changes.
  protocol::Status submit(protocol::DepthFrame frame, const protocol::CameraModel& camera,
                          bool hold);
  // Moves the held frames to the queue in (UAV, sequence) order.
  void releaseHeld();
  // Blocks until the queue is empty and no frame is being integrated.
  void waitIdle();
  // Resume: integrates `frame` at once on the calling thread (not journaled again: it came
  // from the journal, record `journal_index`). Call before any submit().
  protocol::Status integrateReplayed(const protocol::DepthFrame& frame,
                                     const protocol::CameraModel& camera,
                                     uint64_t journal_index = 0);
  // Crash safety: writes the map (TSDF + hit evidence, Mapper::saveState) to the two files
  // (each through a .tmp and a rename), consistent with the journal index it returns. The map
  // is read under the shared lock (integration waits for the copy, not for the disk).
  protocol::Result<MapCheckpointInfo> writeCheckpoint(const std::filesystem::path& tsdf,
                                                      const std::filesystem::path& hits);
  // Resume: replaces the map with a checkpoint's and takes its acknowledgements and counts;
  // then replay the journal after info.journal_index. Call before any submit().
  protocol::Status restoreCheckpoint(const std::filesystem::path& tsdf,
                                     const std::filesystem::path& hits,
                                     const MapCheckpointInfo& info);
  // What the map holds now: frames integrated, per UAV too, and the journal index covered.
  MapCheckpointInfo covered() const;
  uint64_t journalErrors() const { return journal_errors_.load(); }
  // Per UAV, the newest frame sequence number that is safe: journaled and durable (or, with no
  // journal, integrated). Sent to the UAVs in every clock tick (PlanRef::frames_acked).
  std::map<uint32_t, uint64_t> ackedFrames() const;
  // Sets the journal (before any frame is submitted).
  void setJournal(FrameJournal* journal) { config_.journal = journal; }
  size_t queued() const;

  void countReceived() { received_.fetch_add(1, std::memory_order_relaxed); }
  void countRejected() { rejected_.fetch_add(1, std::memory_order_relaxed); }
  FrameCounts counts() const;
  // Resume: frames dropped and refused before the crash (checkpoint.json "counters"); the
  // integrated and received counts come back with the map and the replayed journal.
  void restoreCounts(uint64_t dropped, uint64_t rejected);
  std::vector<double> integrationMs() const;

  // f(const Mapper&) under a shared lock: REST views, exports, mission state.
  template <class F>
  decltype(auto) read(F&& f) const {
    std::shared_lock lock(map_mutex_);
    return f(static_cast<const mapping::Mapper&>(*mapper_));
  }
  // f(const Mapper&, changed blocks since the previous update) with integration paused and
  // readers free to read alongside. One update at a time: each hands its changed blocks to one
  // round.
  template <class F>
  decltype(auto) update(F&& f) {
    std::lock_guard one_round(update_mutex_);
    std::shared_lock lock(map_mutex_);
    std::vector<mapping::BlockIndex> changed;
    changed.swap(changed_since_update_);
    return f(static_cast<const mapping::Mapper&>(*mapper_), changed);
  }

 private:
  struct QueuedFrame {
    protocol::DepthFrame frame;
    protocol::CameraModel camera;
  };
  void worker();
  // false: refused by the map (counted). journal_index: the item's record (0 = none).
  bool integrate(const QueuedFrame& item, uint64_t journal_index);

  MapPipelineConfig config_;
  EventBus* events_;

  mutable std::shared_mutex map_mutex_;
  std::mutex update_mutex_;  // serialises update(), which swaps changed_since_update_
  std::unique_ptr<mapping::Mapper> mapper_;
  // Written by the worker under map_mutex_ held exclusively; swapped by update() under
  // update_mutex_ and map_mutex_ held shared (no writer then, one update at a time).
  std::vector<mapping::BlockIndex> changed_since_update_;
  MapCheckpointInfo covered_;  // guarded by map_mutex_

  mutable std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<QueuedFrame> queue_, held_;
  bool integrating_ = false;
  bool shutdown_ = false;
  std::vector<double> integration_ms_;  // guarded by queue_mutex_

  std::atomic<uint64_t> received_{0}, integrated_{0}, dropped_{0}, rejected_{0};
  std::atomic<uint64_t> journal_errors_{0};

  // Promoted to acked_ as the journal becomes durable, by ackedFrames() (logically const).
  mutable std::mutex ack_mutex_;
  mutable std::map<uint32_t, std::deque<std::pair<uint64_t, uint64_t>>>
      pending_ack_;  // (index, seq)
  mutable std::map<uint32_t, uint64_t> acked_;
  std::thread worker_;
};

}  // namespace gs::server
