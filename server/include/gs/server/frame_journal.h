#pragma once
// FrameJournal: the station's append-only record of every accepted depth frame (issue 22,
// item 4), so that a gsd killed at any moment can rebuild its map from the last checkpoint
// plus the journal's tail, and so that a frame is acknowledged to its UAV only once it can no
// longer be lost (the UAV drops its copy on the ack).
//
// On disk, under <dir>/journal/: segments 000001.seg, 000002.seg, ... of at most about
// segment_bytes each (a record never spans two segments). All integers little-endian.
//   segment header (24 B): magic "GSJS", u16 version, u16 0, u64 first record index,
//                          u32 0, u32 CRC-32 of the 20 bytes before it
//   record header  (40 B): magic "GSJR", u16 version, u16 flags (bit 0: payload is zstd),
//                          u64 index, u64 stored payload bytes, u64 decoded payload bytes,
//                          u32 CRC-32 of the stored payload, u32 CRC-32 of the 36 bytes before it
//   payload (decoded): u32 uav_id, u64 seq, i64 stamp_ns, pose T_W_B (7 f64: t xyz, q wxyz),
//                      camera (u32 width, u32 height, f64 fx fy cx cy min_range_m max_range_m,
//                      pose T_B_C), u32 width, u32 height, width*height u16 depth [mm]
// The header has its own CRC so that a length is trusted only once it is known to be the one
// that was written; even then it is checked against the protocol's image limits and against
// the bytes left in the file before anything is allocated. Record indices start at 1 and
// increase by one across segments, so a gap is corruption, not a lost file.
//
// What "durable" means depends on the policy: kNever = handed to the kernel (survives a
// kill -9 of gsd, which is what issue 22 asks for, but not a power loss); kEveryRecord =
// fdatasync'ed before append returns; kGroup = fdatasync'ed by a background thread, at once
// when a thread waits for a record (waitDurable), else after group_interval or group_records
// records, whichever comes first. Records appended during a flush share the next one (group
// commit): several transport threads cost one disk flush, and append never waits for the disk.
//
// A crash mid-write leaves a torn record at the end of the last segment: replay stops there
// and reports where the valid journal ends; FrameJournal::open truncates it and continues.
// Damage before the last segment is not a crash artefact (earlier segments were flushed
// before the next one was started): open() refuses a damaged segment header there unless told
// to truncate, and replay stops at damaged records there with end_in_last_segment false.
//
// Thread-safe: append from any thread. Errors as values; a failed write or flush makes the
// journal refuse further appends (after a failed fsync the kernel may have dropped the dirty
// pages, so retrying could report durable what is not).

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "gs/protocol/messages.h"
#include "gs/protocol/result.h"
#include "gs/protocol/validation.h"

namespace gs::server {

struct JournalConfig {
  enum class FsyncPolicy { kNever, kEveryRecord, kGroup };
  enum class Compression { kNone, kZstd };

  std::filesystem::path dir;                // gsd's --out; segments go to dir/journal/
  size_t segment_bytes = size_t{64} << 20;  // a new segment once this is reached
  FsyncPolicy fsync = FsyncPolicy::kGroup;
  std::chrono::milliseconds group_interval{20};  // kGroup: longest wait before a flush
  size_t group_records = 8;                      // kGroup: flush once this many are pending
  // Depth compression. Stereo depth is noisy in its low bits: zstd -1 stores 0.67 of the raw
  // bytes for ~1.4 ms more CPU a 752x434 frame on the transport thread (bench_frame_journal),
  // so it is off by default; worth it when disk, not CPU, is short.
  Compression compression = Compression::kNone;
  int zstd_level = 1;
  // open(): true = cut the journal at a damaged segment header before the last segment
  // (losing the segments after it) instead of refusing to start.
  bool truncate_corrupt = false;
  protocol::ValidationLimits limits;  // bounds every decoded size (max_image_side, _pixels)
};

// One frame as it was accepted: the frame and the camera its UAV had registered.
struct JournalRecord {
  uint64_t index = 0;
  protocol::DepthFrame frame;
  protocol::CameraModel camera;
};

// Where a record starts (or the valid journal ends) on disk.
struct JournalPosition {
  uint32_t segment = 0;  // 1 = 000001.seg; 0 = no segment
  uint64_t offset = 0;   // bytes from the segment's start
  friend bool operator==(const JournalPosition&, const JournalPosition&) = default;
};

// What a scan or replay found.
struct JournalScan {
  uint64_t first_index = 0;         // index of the journal's first record (0: none)
  uint64_t last_index = 0;          // last valid record (0: none)
  uint64_t valid_records = 0;       // records read and verified (segments skipped by seek: not)
  uint64_t delivered = 0;           // records handed to the replay callback
  JournalPosition end;              // just after the last valid record
  uint64_t valid_bytes = 0;         // segment files' bytes up to `end`
  uint64_t invalid_bytes = 0;       // bytes after `end` (torn tail, damage, later segments)
  bool end_in_last_segment = true;  // the damage (if any) is in the last segment
  protocol::Status tail_error;      // why the scan stopped early: file, offset, reason; empty
                                    // when every byte was a valid record
};

// Reads a journal in order, verifying every checksum. Never allocates more than the
// limits allow a record to be, whatever the bytes say.
class JournalReader {
 public:
  // Lists the segments of dir/journal/ (a missing journal is an empty one).
  static protocol::Result<JournalReader> open(const std::filesystem::path& dir,
                                              const protocol::ValidationLimits& limits = {});

  // The next record with index >= from (see seek), decoded into *out; false at the end of
  // the valid journal (then scan() says why it ended). Records before `from` are verified
  // but not decoded.
  bool next(JournalRecord* out);
  // Skips whole segments that end before `index` (by their headers) and later records.
  void seek(uint64_t index);
  // What was read so far; complete once next() returned false. Segments skipped by seek()
  // are not counted in valid_records.
  const JournalScan& scan() const;

  JournalReader(JournalReader&&) noexcept;
  JournalReader& operator=(JournalReader&&) noexcept;
  ~JournalReader();

 private:
  struct Impl;
  explicit JournalReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Replays every valid record with index >= from_index in order. A callback error stops the
// replay and is returned; a torn or damaged tail is not an error (scan.tail_error says where).
protocol::Result<JournalScan> replay(
    const std::filesystem::path& dir, uint64_t from_index,
    const std::function<protocol::Status(const JournalRecord&)>& callback,
    const protocol::ValidationLimits& limits = {});

// Finds where the valid journal ends without decoding, as open() does: checks every segment
// header and every record of the last segment (the only place a crash leaves a torn tail;
// earlier segments were flushed before the next began). replay() verifies every record it
// reads, so damage in an earlier segment is found there, with end_in_last_segment false.
protocol::Result<JournalScan> scanJournal(const std::filesystem::path& dir,
                                          const protocol::ValidationLimits& limits = {});

class FrameJournal {
 public:
  // Creates dir/journal/ or continues an existing journal after its last valid record,
  // truncating a torn tail first (what it cut is in recovered()).
  static protocol::Result<std::unique_ptr<FrameJournal>> open(const JournalConfig& config);
  ~FrameJournal();  // flushes (per policy) and stops the flusher
  FrameJournal(const FrameJournal&) = delete;
  FrameJournal& operator=(const FrameJournal&) = delete;

  // Appends one accepted frame; returns its index. The frame is durable (per the policy)
  // once durableIndex() >= the index. Refuses a frame whose image does not match its size.
  protocol::Result<uint64_t> append(const protocol::DepthFrame& frame,
                                    const protocol::CameraModel& camera);

  uint64_t lastIndex() const;     // last appended (0: none yet)
  uint64_t durableIndex() const;  // every record up to here is durable (0: none)
  // Waits until `index` is durable; false on timeout or once the journal failed.
  bool waitDurable(uint64_t index, std::chrono::milliseconds timeout);
  // Called with the new durable index, from the thread that made it durable (the appending
  // thread, or the flusher for kGroup). Keep it short: acks go out from here.
  void onDurable(std::function<void(uint64_t durable_index)> callback);
  // Makes everything appended so far durable now, whatever the policy (checkpoints, exit).
  protocol::Status flush();

  // Deletes the closed segments whose every record is below `index` (the checkpoint covers
  // them); returns how many files went. The segment being written is never deleted, so the
  // index keeps counting after a restart.
  protocol::Result<size_t> dropBefore(uint64_t index);

  protocol::Status failed() const;  // the sticky write/flush error, if any
  // What open() found (valid_records counts the last segment's records only).
  const JournalScan& recovered() const { return recovered_; }
  uint64_t bytesOnDisk() const;  // all segments, headers included
  const JournalConfig& config() const { return config_; }

 private:
  struct Segment;
  struct ClosedSegment {
    uint32_t number;
    uint64_t first_index;
    uint64_t bytes;
  };
  explicit FrameJournal(JournalConfig config);
  protocol::Status openSegment(uint32_t number, uint64_t first_index);
  protocol::Status syncLocked(std::unique_lock<std::mutex>& lock);
  void publishDurable(uint64_t index);
  void flusherLoop();

  JournalConfig config_;
  JournalScan recovered_;
  mutable std::mutex mutex_;
  std::condition_variable flusher_cv_;
  std::condition_variable durable_cv_;
  std::shared_ptr<Segment> segment_;
  uint64_t last_index_ = 0;
  uint64_t durable_index_ = 0;
  uint64_t synced_target_ = 0;         // highest index a running flush covers
  int waiters_ = 0;                    // threads in waitDurable: kGroup flushes at once for them
  std::vector<ClosedSegment> closed_;  // before segment_, oldest first
  protocol::Status failed_;
  bool stop_ = false;
  std::mutex callback_mutex_;  // keeps onDurable calls ordered and increasing
  uint64_t published_ = 0;
  std::function<void(uint64_t)> on_durable_;
  std::thread flusher_;
};

}  // namespace gs::server
