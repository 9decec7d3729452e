#include "gs/server/map_pipeline.h"

#include <fstream>
#include <sstream>

#include "gs/server/frame_journal.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <tuple>

namespace gs::server {

MapPipeline::MapPipeline(const mapping::MapperConfig& mapper_config, MapPipelineConfig config,
                         EventBus* events)
    : config_(config),
      events_(events),
      mapper_(std::make_unique<mapping::Mapper>(mapper_config)),
      worker_([this] { worker(); }) {}

MapPipeline::~MapPipeline() {
  {
    std::lock_guard lock(queue_mutex_);
    shutdown_ = true;
  }
  queue_cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

protocol::Status MapPipeline::submit(protocol::DepthFrame frame,
                                     const protocol::CameraModel& camera, bool hold) {
  {
    std::lock_guard lock(queue_mutex_);
    if (queue_.size() + held_.size() >= config_.queue_capacity) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      spdlog::warn("integration behind: dropped frame {} of UAV {} ({} waiting)", frame.seq,
                   frame.uav_id, queue_.size() + held_.size());
      return protocol::makeError("queue", "integration is behind; frame dropped");
    }
    (hold ? held_ : queue_).push_back(QueuedFrame{std::move(frame), camera});
  }
  queue_cv_.notify_one();
  return std::nullopt;
}

void MapPipeline::releaseHeld() {
  {
    std::lock_guard lock(queue_mutex_);
    std::sort(held_.begin(), held_.end(), [](const QueuedFrame& a, const QueuedFrame& b) {
      return std::tie(a.frame.uav_id, a.frame.seq) < std::tie(b.frame.uav_id, b.frame.seq);
    });
    for (auto& f : held_) queue_.push_back(std::move(f));
    held_.clear();
  }
  queue_cv_.notify_all();
}

void MapPipeline::waitIdle() {
  std::unique_lock lock(queue_mutex_);
  queue_cv_.wait(lock, [&] { return shutdown_ || (queue_.empty() && !integrating_); });
}

size_t MapPipeline::queued() const {
  std::lock_guard lock(queue_mutex_);
  return queue_.size() + held_.size();
}

MapCheckpointInfo MapPipeline::covered() const {
  std::shared_lock lock(map_mutex_);
  return covered_;
}

std::map<uint32_t, uint64_t> MapPipeline::ackedFrames() const {
  const uint64_t durable = config_.journal ? config_.journal->durableIndex() : 0;
  std::lock_guard lock(ack_mutex_);
  for (auto& [uav, pending] : pending_ack_) {
    while (!pending.empty() && pending.front().first <= durable) {
      acked_[uav] = std::max(acked_[uav], pending.front().second);
      pending.pop_front();
    }
  }
  return acked_;
}

void MapPipeline::restoreCounts(uint64_t dropped, uint64_t rejected) {
  dropped_.store(dropped);
  rejected_.store(rejected);
}

FrameCounts MapPipeline::counts() const {
  return {received_.load(), integrated_.load(), dropped_.load(), rejected_.load()};
}

std::vector<double> MapPipeline::integrationMs() const {
  std::lock_guard lock(queue_mutex_);
  return integration_ms_;
}

void MapPipeline::worker() {
  for (;;) {
    QueuedFrame item;
    {
      std::unique_lock lock(queue_mutex_);
      queue_cv_.wait(lock, [&] { return shutdown_ || !queue_.empty(); });
      if (shutdown_) return;
      item = std::move(queue_.front());
      queue_.pop_front();
      integrating_ = true;
    }
    uint64_t journal_index = 0;
    if (config_.journal) {
      // Journaled before the map changes: a crash after this point replays it.
      if (auto r = config_.journal->append(item.frame, item.camera); !r) {
        const uint64_t n = journal_errors_.fetch_add(1) + 1;
        if ((n & (n - 1)) == 0) {
          spdlog::error("journal: frame {} of UAV {} not journaled ({} so far): {}", item.frame.seq,
                        item.frame.uav_id, n, r.error().message());
        }
      } else {
        journal_index = *r;
        std::lock_guard lock(ack_mutex_);
        pending_ack_[item.frame.uav_id].emplace_back(*r, item.frame.seq);
      }
    }
    if (integrate(item, journal_index) && !config_.journal) {
      std::lock_guard lock(ack_mutex_);
      acked_[item.frame.uav_id] = std::max(acked_[item.frame.uav_id], item.frame.seq);
    }
    {
      std::lock_guard lock(queue_mutex_);
      integrating_ = false;
    }
    queue_cv_.notify_all();
  }
}

protocol::Status MapPipeline::integrateReplayed(const protocol::DepthFrame& frame,
                                                const protocol::CameraModel& camera,
                                                uint64_t journal_index) {
  received_.fetch_add(1, std::memory_order_relaxed);
  {
    std::lock_guard lock(ack_mutex_);  // it is in the journal: acknowledged
    acked_[frame.uav_id] = std::max(acked_[frame.uav_id], frame.seq);
  }
  if (!integrate(QueuedFrame{frame, camera}, journal_index)) {
    return protocol::makeError("journal", "frame " + std::to_string(frame.seq) + " of UAV " +
                                              std::to_string(frame.uav_id) +
                                              " refused by the map on replay");
  }
  return std::nullopt;
}

bool MapPipeline::integrate(const QueuedFrame& item, uint64_t journal_index) {
  const auto& f = item.frame;
  const auto& cam = item.camera;
  mapping::DepthFrame df;
  df.width = static_cast<int>(f.image.width);
  df.height = static_cast<int>(f.image.height);
  df.depth_mm = f.image.depth_mm;
  df.intrinsics = {cam.fx, cam.fy, cam.cx, cam.cy, cam.min_range_m, cam.max_range_m};
  df.T_W_C = f.T_W_B.isometry() * cam.T_B_C.isometry();
  mapping::IntegrationResult result;
  {
    std::unique_lock map_lock(map_mutex_);
    result = mapper_->integrate(df);
    changed_since_update_.insert(changed_since_update_.end(), result.changed_blocks.begin(),
                                 result.changed_blocks.end());
    // A refused frame is covered too: replaying it would be refused again.
    if (journal_index > 0) covered_.journal_index = std::max(covered_.journal_index, journal_index);
    if (result.ok()) {
      ++covered_.frames_integrated;
      ++covered_.frames_per_uav[f.uav_id];
      uint64_t& last = covered_.last_seq[f.uav_id];
      last = std::max(last, f.seq);
    }
  }
  if (!result.ok()) {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    spdlog::warn("frame {} of UAV {} refused by the map: {}", f.seq, f.uav_id,
                 result.status.message);
    return false;
  }
  {
    std::lock_guard lock(queue_mutex_);
    integration_ms_.push_back(result.stats.milliseconds);
  }
  // Counted after the map changed: whoever sees the count sees the frame in the map.
  integrated_.fetch_add(1, std::memory_order_release);
  if (events_) {
    events_->publish("frame", {{"uav", f.uav_id},
                               {"seq", f.seq},
                               {"blocks", result.changed_blocks.size()},
                               {"ms", result.stats.milliseconds}});
  }
  return true;
}

namespace {

// Through a .tmp and a rename: a crash leaves the old file or the new one, never half of one.
protocol::Status writeAtomically(const std::filesystem::path& path,
                                 const std::vector<char>& bytes) {
  const auto tmp = std::filesystem::path(path.string() + ".tmp");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) return protocol::makeError("checkpoint", "cannot write " + tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    return protocol::makeError("checkpoint", "cannot rename " + tmp.string() + ": " + ec.message());
  return std::nullopt;
}

}  // namespace

protocol::Result<MapCheckpointInfo> MapPipeline::writeCheckpoint(
    const std::filesystem::path& tsdf, const std::filesystem::path& hits) {
  std::vector<char> tsdf_bytes, hit_bytes;
  MapCheckpointInfo info;
  {
    std::shared_lock lock(map_mutex_);
    mapper_->serializeState(&tsdf_bytes, &hit_bytes);
    info = covered_;
  }
  if (auto e = writeAtomically(tsdf, tsdf_bytes)) return *e;
  if (auto e = writeAtomically(hits, hit_bytes)) return *e;
  return info;
}

protocol::Status MapPipeline::restoreCheckpoint(const std::filesystem::path& tsdf,
                                                const std::filesystem::path& hits,
                                                const MapCheckpointInfo& info) {
  std::ifstream tsdf_in(tsdf, std::ios::binary), hits_in(hits, std::ios::binary);
  if (!tsdf_in || !hits_in) {
    return protocol::makeError("checkpoint",
                               "cannot read " + tsdf.string() + " or " + hits.string());
  }
  {
    std::unique_lock lock(map_mutex_);
    if (auto s = mapper_->loadState(tsdf_in, hits_in); !s.ok()) {
      return protocol::makeError("checkpoint", s.message);
    }
    covered_ = info;
    // The planner starts from the whole restored map.
    changed_since_update_ = mapper_->layer().blockIndices();
  }
  integrated_.store(info.frames_integrated);
  received_.fetch_add(info.frames_integrated);
  std::lock_guard lock(ack_mutex_);
  for (const auto& [uav, seq] : info.last_seq) acked_[uav] = std::max(acked_[uav], seq);
  return std::nullopt;
}

}  // namespace gs::server
