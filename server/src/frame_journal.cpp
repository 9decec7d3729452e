#include "gs/server/frame_journal.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>
#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <system_error>

#include "journal_format.h"

namespace gs::server {

// The format helpers, with the fs / Error / makeError / Result / Status names they use.
using namespace journal;  // NOLINT

// ---------------------------------------------------------------------------------------------
// Writer

struct FrameJournal::Segment {
  uint32_t number = 0;
  uint64_t first_index = 0;
  uint64_t size = 0;
  fs::path path;
  int fd = -1;
  ~Segment() {
    if (fd >= 0) ::close(fd);
  }
};

namespace {

// One encoding buffer and zstd context per appending thread: frames are ~650 kB.
struct EncodeScratch {
  std::vector<uint8_t> raw;
  std::vector<uint8_t> compressed;
  ZSTD_CCtx* cctx = nullptr;
  ~EncodeScratch() {
    if (cctx) ZSTD_freeCCtx(cctx);
  }
};

void encodePayload(const protocol::DepthFrame& f, const protocol::CameraModel& c,
                   std::vector<uint8_t>* out) {
  const size_t pixels = f.image.depth_mm.size();
  out->resize(kFixedPayloadBytes + 2 * pixels);
  uint8_t* p = out->data();
  put<uint32_t>(p, f.uav_id);
  put<uint64_t>(p, f.seq);
  put<int64_t>(p, f.stamp_ns);
  putPose(p, f.T_W_B);
  put<uint32_t>(p, c.width);
  put<uint32_t>(p, c.height);
  put<double>(p, c.fx);
  put<double>(p, c.fy);
  put<double>(p, c.cx);
  put<double>(p, c.cy);
  put<double>(p, c.min_range_m);
  put<double>(p, c.max_range_m);
  putPose(p, c.T_B_C);
  put<uint32_t>(p, f.image.width);
  put<uint32_t>(p, f.image.height);
  if (pixels > 0) std::memcpy(p, f.image.depth_mm.data(), 2 * pixels);
}

Status writeAll(int fd, const fs::path& path, const uint8_t* a, size_t na, const uint8_t* b,
                size_t nb) {
  iovec iov[2] = {{const_cast<uint8_t*>(a), na}, {const_cast<uint8_t*>(b), nb}};
  int first = 0;
  while (first < 2) {
    const ssize_t w = ::writev(fd, iov + first, 2 - first);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) return ioError(path, "write record", errno);
    size_t n = static_cast<size_t>(w);
    while (first < 2 && n >= iov[first].iov_len) {
      n -= iov[first].iov_len;
      ++first;
    }
    if (first < 2) {
      iov[first].iov_base = static_cast<uint8_t*>(iov[first].iov_base) + n;
      iov[first].iov_len -= n;
    }
  }
  return std::nullopt;
}

}  // namespace

FrameJournal::FrameJournal(JournalConfig config) : config_(std::move(config)) {}

Result<std::unique_ptr<FrameJournal>> FrameJournal::open(const JournalConfig& config) {
  if (config.dir.empty()) return makeError("journal.dir", "empty");
  if (config.segment_bytes < kSegmentHeaderBytes + kRecordHeaderBytes)
    return makeError("journal.segment_bytes", "below the size of two headers");
  if (config.fsync == JournalConfig::FsyncPolicy::kGroup && config.group_records == 0)
    return makeError("journal.group_records", "must be at least 1");
  const fs::path jdir = journalDir(config.dir);
  std::error_code ec;
  fs::create_directories(jdir, ec);
  if (ec) return makeError(jdir.string(), "create journal directory: " + ec.message());

  auto scan = scanJournal(config.dir, config.limits);
  if (!scan) return scan.error();
  if (scan->tail_error && !scan->end_in_last_segment && !config.truncate_corrupt)
    return makeError(scan->tail_error->field,
                     scan->tail_error->reason +
                         " (before the last segment: not a torn tail; set truncate_corrupt to "
                         "cut the journal there)");

  std::unique_ptr<FrameJournal> j(new FrameJournal(config));
  j->recovered_ = scan.value();
  const JournalPosition end = scan->end;

  // Cut the invalid tail: later segments go, the segment holding `end` is truncated there.
  auto segs = listSegments(jdir);
  if (!segs) return segs.error();
  bool changed = false;
  for (const auto& s : segs.value()) {
    if (s.number > end.segment) {
      if (!fs::remove(s.path, ec) || ec)
        return makeError(s.path.string(), "remove: " + ec.message());
      changed = true;
    }
  }
  j->last_index_ = scan->last_index;
  const bool syncing = config.fsync != JournalConfig::FsyncPolicy::kNever;
  for (const auto& s : segs.value()) {
    if (s.number > end.segment) continue;
    const uint64_t size = fs::file_size(s.path, ec);
    if (ec) return makeError(s.path.string(), "size: " + ec.message());
    if (s.number < end.segment) {
      auto h = [&]() -> Result<SegmentHeader> {
        const int fd = ::open(s.path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) return ioError(s.path, "open segment", errno);
        auto r = readSegmentHeader(fd, s.path, size);
        ::close(fd);
        return r;
      }();
      if (!h) return h.error();
      j->closed_.push_back({s.number, h->first_index, size});
      continue;
    }
    // The last valid segment: reopen for appending after its last valid record.
    auto seg = std::make_shared<Segment>();
    seg->number = s.number;
    seg->path = s.path;
    seg->fd = ::open(s.path.c_str(), O_WRONLY | O_CLOEXEC);
    if (seg->fd < 0) return ioError(s.path, "open segment for append", errno);
    if (size != end.offset) {
      if (::ftruncate(seg->fd, static_cast<off_t>(end.offset)) != 0)
        return ioError(s.path, "truncate torn tail", errno);
      changed = true;
    }
    if (::lseek(seg->fd, static_cast<off_t>(end.offset), SEEK_SET) < 0)
      return ioError(s.path, "seek", errno);
    seg->size = end.offset;
    {
      const int fd = ::open(s.path.c_str(), O_RDONLY | O_CLOEXEC);
      if (fd < 0) return ioError(s.path, "open segment", errno);
      auto h = readSegmentHeader(fd, s.path, end.offset);
      ::close(fd);
      if (!h) return h.error();
      seg->first_index = h->first_index;
    }
    // What survived the crash counts as durable from here on: flush it once.
    if (::fdatasync(seg->fd) != 0) return ioError(s.path, "fdatasync", errno);
    j->segment_ = std::move(seg);
  }
  if (changed && syncing) {
    if (auto e = syncDir(jdir)) return *e;
  }
  if (!j->segment_) {
    const uint32_t number = j->closed_.empty() ? 1 : j->closed_.back().number + 1;
    if (auto e = j->openSegment(number, j->last_index_ + 1)) return *e;
  }
  j->durable_index_ = j->last_index_;
  j->synced_target_ = j->last_index_;
  if (config.fsync == JournalConfig::FsyncPolicy::kGroup)
    j->flusher_ = std::thread([p = j.get()] { p->flusherLoop(); });
  return j;
}

FrameJournal::~FrameJournal() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  flusher_cv_.notify_all();
  durable_cv_.notify_all();
  if (flusher_.joinable()) flusher_.join();
  if (config_.fsync != JournalConfig::FsyncPolicy::kNever) flush();
}

// Creates segment `number` starting at `first_index` and makes it the one written. Caller
// holds mutex_ (or is open()).
Status FrameJournal::openSegment(uint32_t number, uint64_t first_index) {
  auto seg = std::make_shared<Segment>();
  seg->number = number;
  seg->first_index = first_index;
  seg->path = journalDir(config_.dir) / segmentName(number);
  seg->fd = ::open(seg->path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (seg->fd < 0) return ioError(seg->path, "create segment", errno);
  uint8_t h[kSegmentHeaderBytes];
  encodeSegmentHeader(first_index, h);
  if (auto e = writeAll(seg->fd, seg->path, h, sizeof(h), nullptr, 0)) return e;
  seg->size = kSegmentHeaderBytes;
  if (config_.fsync != JournalConfig::FsyncPolicy::kNever) {
    // The file's name must survive too, or a flushed record can vanish with its segment.
    if (::fdatasync(seg->fd) != 0) return ioError(seg->path, "fdatasync", errno);
    if (auto e = syncDir(journalDir(config_.dir))) return e;
  }
  segment_ = std::move(seg);
  return std::nullopt;
}

Result<uint64_t> FrameJournal::append(const protocol::DepthFrame& frame,
                                      const protocol::CameraModel& camera) {
  const auto& img = frame.image;
  if (img.width > config_.limits.max_image_side || img.height > config_.limits.max_image_side)
    return makeError("image", std::to_string(img.width) + "x" + std::to_string(img.height) +
                                  " exceeds max_image_side");
  if (uint64_t{img.width} * img.height > config_.limits.max_image_pixels)
    return makeError("image", std::to_string(img.width) + "x" + std::to_string(img.height) +
                                  " exceeds max_image_pixels");
  if (uint64_t{img.width} * img.height != img.depth_mm.size())
    return makeError("image.depth_mm", std::to_string(img.depth_mm.size()) + " pixels for " +
                                           std::to_string(img.width) + "x" +
                                           std::to_string(img.height));

  // Encoding and checksums are the expensive part: done before taking the lock, so that
  // transport threads only serialize on the write itself.
  thread_local EncodeScratch scratch;
  encodePayload(frame, camera, &scratch.raw);
  RecordHeader h;
  h.raw = scratch.raw.size();
  const uint8_t* payload = scratch.raw.data();
  size_t payload_n = scratch.raw.size();
  if (config_.compression == JournalConfig::Compression::kZstd) {
    if (!scratch.cctx) scratch.cctx = ZSTD_createCCtx();
    scratch.compressed.resize(ZSTD_compressBound(scratch.raw.size()));
    const size_t r =
        ZSTD_compressCCtx(scratch.cctx, scratch.compressed.data(), scratch.compressed.size(),
                          scratch.raw.data(), scratch.raw.size(), config_.zstd_level);
    if (ZSTD_isError(r)) return makeError("journal.compression", ZSTD_getErrorName(r));
    if (r < scratch.raw.size()) {  // keep it raw when zstd does not pay
      h.flags = kFlagZstd;
      payload = scratch.compressed.data();
      payload_n = r;
    }
  }
  h.stored = payload_n;
  h.payload_crc = crc(payload, payload_n);

  std::unique_lock lock(mutex_);
  if (failed_) return *failed_;
  if (stop_) return makeError(config_.dir.string(), "journal is closing");
  const uint64_t record_bytes = kRecordHeaderBytes + payload_n;
  if (segment_->size > kSegmentHeaderBytes &&
      segment_->size + record_bytes > config_.segment_bytes) {
    // Rotate. The old segment is flushed first, so that damage before the last segment is
    // never a crash artefact (see open()).
    if (config_.fsync != JournalConfig::FsyncPolicy::kNever && ::fdatasync(segment_->fd) != 0) {
      failed_ = ioError(segment_->path, "fdatasync", errno);
      durable_cv_.notify_all();
      return *failed_;
    }
    closed_.push_back({segment_->number, segment_->first_index, segment_->size});
    if (auto e = openSegment(segment_->number + 1, last_index_ + 1)) {
      failed_ = e;
      durable_cv_.notify_all();
      return *e;
    }
  }
  h.index = last_index_ + 1;
  uint8_t hb[kRecordHeaderBytes];
  encodeRecordHeader(h, hb);
  if (auto e = writeAll(segment_->fd, segment_->path, hb, sizeof(hb), payload, payload_n)) {
    // A partial record would be a torn tail in the middle of the journal: cut it, and stop
    // appending either way (the disk is full or failing).
    if (::ftruncate(segment_->fd, static_cast<off_t>(segment_->size)) == 0)
      ::lseek(segment_->fd, static_cast<off_t>(segment_->size), SEEK_SET);
    failed_ = e;
    durable_cv_.notify_all();
    return *e;
  }
  segment_->size += record_bytes;
  last_index_ = h.index;
  const uint64_t index = h.index;

  switch (config_.fsync) {
    case JournalConfig::FsyncPolicy::kNever:
      durable_index_ = index;
      lock.unlock();
      durable_cv_.notify_all();
      publishDurable(index);
      break;
    case JournalConfig::FsyncPolicy::kEveryRecord:
      if (auto e = syncLocked(lock)) return *e;
      break;
    case JournalConfig::FsyncPolicy::kGroup:
      if (last_index_ - synced_target_ >= config_.group_records) {
        lock.unlock();
        flusher_cv_.notify_one();
      }
      break;
  }
  return index;
}

// Flushes the segment being written up to the last appended record, without holding the lock
// during the flush: appends go on meanwhile and the next flush covers them (group commit).
// Records of closed segments were flushed when their segment was closed.
Status FrameJournal::syncLocked(std::unique_lock<std::mutex>& lock) {
  if (failed_) return failed_;
  const uint64_t target = last_index_;
  if (target <= durable_index_) return std::nullopt;
  std::shared_ptr<Segment> seg = segment_;
  synced_target_ = std::max(synced_target_, target);
  lock.unlock();
  const int r = ::fdatasync(seg->fd);
  const int err = errno;
  lock.lock();
  if (r != 0) {
    if (!failed_) failed_ = ioError(seg->path, "fdatasync", err);
    lock.unlock();
    durable_cv_.notify_all();
    lock.lock();
    return failed_;
  }
  bool advanced = false;
  if (target > durable_index_) {
    durable_index_ = target;
    advanced = true;
  }
  lock.unlock();
  if (advanced) {
    durable_cv_.notify_all();
    publishDurable(target);
  }
  lock.lock();
  return std::nullopt;
}

void FrameJournal::publishDurable(uint64_t index) {
  std::lock_guard cb(callback_mutex_);
  if (!on_durable_ || index <= published_) return;
  published_ = index;
  on_durable_(index);
}

void FrameJournal::flusherLoop() {
  std::unique_lock lock(mutex_);
  while (!stop_) {
    // Someone waiting for an ack is not kept waiting for the interval: the flush starts now,
    // and whatever is appended while it runs goes into the next one (the group).
    flusher_cv_.wait_for(lock, config_.group_interval, [&] {
      return stop_ || last_index_ - synced_target_ >= config_.group_records ||
             (waiters_ > 0 && last_index_ > synced_target_);
    });
    if (failed_) break;
    if (last_index_ > durable_index_) syncLocked(lock);
  }
}

Status FrameJournal::flush() {
  std::unique_lock lock(mutex_);
  return syncLocked(lock);
}

uint64_t FrameJournal::lastIndex() const {
  std::lock_guard lock(mutex_);
  return last_index_;
}

uint64_t FrameJournal::durableIndex() const {
  std::lock_guard lock(mutex_);
  return durable_index_;
}

bool FrameJournal::waitDurable(uint64_t index, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  if (durable_index_ >= index) return true;
  ++waiters_;
  if (config_.fsync == JournalConfig::FsyncPolicy::kGroup) flusher_cv_.notify_one();
  durable_cv_.wait_for(lock, timeout,
                       [&] { return durable_index_ >= index || failed_.has_value() || stop_; });
  --waiters_;
  return durable_index_ >= index;
}

void FrameJournal::onDurable(std::function<void(uint64_t)> callback) {
  std::lock_guard cb(callback_mutex_);
  on_durable_ = std::move(callback);
}

Status FrameJournal::failed() const {
  std::lock_guard lock(mutex_);
  return failed_;
}

uint64_t FrameJournal::bytesOnDisk() const {
  std::lock_guard lock(mutex_);
  uint64_t n = segment_ ? segment_->size : 0;
  for (const auto& c : closed_) n += c.bytes;
  return n;
}

Result<size_t> FrameJournal::dropBefore(uint64_t index) {
  std::lock_guard lock(mutex_);
  size_t removed = 0;
  // closed_[i] ends where the next segment starts.
  while (!closed_.empty()) {
    const uint64_t next_first = closed_.size() > 1 ? closed_[1].first_index : segment_->first_index;
    if (next_first > index) break;
    const fs::path p = journalDir(config_.dir) / segmentName(closed_.front().number);
    std::error_code ec;
    fs::remove(p, ec);
    if (ec) return makeError(p.string(), "remove: " + ec.message());
    closed_.erase(closed_.begin());
    ++removed;
  }
  return removed;
}

}  // namespace gs::server
