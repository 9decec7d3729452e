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

namespace gs::server {

namespace fs = std::filesystem;
using protocol::Error;
using protocol::makeError;
using protocol::Result;
using protocol::Status;

static_assert(std::endian::native == std::endian::little,
              "the journal's encoding is written with memcpy: little-endian hosts only");

namespace {

constexpr uint32_t kSegmentMagic = 0x534a5347;  // "GSJS" as bytes
constexpr uint32_t kRecordMagic = 0x524a5347;   // "GSJR" as bytes
constexpr uint16_t kVersion = 1;
constexpr uint16_t kFlagZstd = 1;
constexpr size_t kSegmentHeaderBytes = 24;
constexpr size_t kRecordHeaderBytes = 40;
// uav_id, seq, stamp, pose, camera (w, h, 6 f64, pose), width, height.
constexpr size_t kFixedPayloadBytes = 4 + 8 + 8 + 56 + (8 + 48 + 56) + 8;

uint32_t crc(const void* data, size_t n, uint32_t seed = 0) {
  // zlib's crc32 takes uInt lengths; records are far below 4 GiB but loop anyway.
  uLong c = seed;
  auto* p = static_cast<const Bytef*>(data);
  while (n > 0) {
    const uInt chunk = static_cast<uInt>(std::min<size_t>(n, 1u << 30));
    c = crc32(c, p, chunk);
    p += chunk;
    n -= chunk;
  }
  return static_cast<uint32_t>(c);
}

template <typename T>
void put(uint8_t*& p, T v) {
  std::memcpy(p, &v, sizeof(T));
  p += sizeof(T);
}
template <typename T>
T get(const uint8_t*& p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  p += sizeof(T);
  return v;
}

void putPose(uint8_t*& p, const protocol::Pose& pose) {
  for (int i = 0; i < 3; ++i) put<double>(p, pose.translation[i]);
  put<double>(p, pose.rotation.w());
  put<double>(p, pose.rotation.x());
  put<double>(p, pose.rotation.y());
  put<double>(p, pose.rotation.z());
}
protocol::Pose getPose(const uint8_t*& p) {
  protocol::Pose pose;
  for (int i = 0; i < 3; ++i) pose.translation[i] = get<double>(p);
  const double w = get<double>(p), x = get<double>(p), y = get<double>(p), z = get<double>(p);
  pose.rotation = Eigen::Quaterniond(w, x, y, z);
  return pose;
}

uint64_t maxRawPayload(const protocol::ValidationLimits& limits) {
  const uint64_t side = limits.max_image_side;
  return kFixedPayloadBytes + 2 * std::min(side * side, limits.max_image_pixels);
}
uint64_t maxStoredPayload(const protocol::ValidationLimits& limits) {
  return ZSTD_compressBound(maxRawPayload(limits));
}

std::string segmentName(uint32_t number) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06u.seg", number);
  return buf;
}

// The segment number of a file name like 000012.seg; 0 when it is not a segment.
uint32_t segmentNumber(const fs::path& p) {
  const std::string name = p.filename().string();
  if (name.size() < 10 || name.size() > 14 || name.substr(name.size() - 4) != ".seg") return 0;
  uint64_t n = 0;
  for (size_t i = 0; i + 4 < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9') return 0;
    n = n * 10 + static_cast<uint64_t>(name[i] - '0');
  }
  return n > 0 && n <= std::numeric_limits<uint32_t>::max() ? static_cast<uint32_t>(n) : 0;
}

std::string errnoText(int err) { return std::error_code(err, std::generic_category()).message(); }

Error ioError(const fs::path& p, const std::string& what, int err) {
  return makeError(p.string(), what + ": " + errnoText(err));
}

std::string at(const fs::path& p, uint64_t offset) {
  return p.string() + " @" + std::to_string(offset);
}

// Reads exactly n bytes at offset; false on a short read.
bool preadAll(int fd, void* buf, size_t n, uint64_t offset) {
  auto* p = static_cast<uint8_t*>(buf);
  while (n > 0) {
    const ssize_t r = ::pread(fd, p, n, static_cast<off_t>(offset));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    n -= static_cast<size_t>(r);
    offset += static_cast<uint64_t>(r);
  }
  return true;
}

Status syncDir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return ioError(dir, "open directory", errno);
  const int r = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (r != 0) return ioError(dir, "fsync directory", err);
  return std::nullopt;
}

struct SegmentHeader {
  uint64_t first_index = 0;
};

void encodeSegmentHeader(uint64_t first_index, uint8_t* out) {
  uint8_t* p = out;
  put<uint32_t>(p, kSegmentMagic);
  put<uint16_t>(p, kVersion);
  put<uint16_t>(p, 0);
  put<uint64_t>(p, first_index);
  put<uint32_t>(p, 0);
  put<uint32_t>(p, crc(out, 20));
}

// Reads and checks a segment header; the error names the file.
Result<SegmentHeader> readSegmentHeader(int fd, const fs::path& path, uint64_t file_size) {
  if (file_size < kSegmentHeaderBytes)
    return makeError(at(path, 0), "torn segment header (" + std::to_string(file_size) + " of " +
                                      std::to_string(kSegmentHeaderBytes) + " bytes)");
  uint8_t h[kSegmentHeaderBytes];
  if (!preadAll(fd, h, sizeof(h), 0)) return ioError(path, "read segment header", errno);
  const uint8_t* p = h;
  const auto magic = get<uint32_t>(p);
  const auto version = get<uint16_t>(p);
  get<uint16_t>(p);
  const auto first = get<uint64_t>(p);
  get<uint32_t>(p);
  const auto sum = get<uint32_t>(p);
  if (magic != kSegmentMagic) return makeError(at(path, 0), "not a journal segment (magic)");
  if (sum != crc(h, 20)) return makeError(at(path, 0), "segment header checksum mismatch");
  if (version != kVersion)
    return makeError(at(path, 0), "segment format version " + std::to_string(version) +
                                      ", this build reads " + std::to_string(kVersion));
  if (first == 0) return makeError(at(path, 0), "segment first index 0 (indices start at 1)");
  return SegmentHeader{first};
}

struct RecordHeader {
  uint16_t flags = 0;
  uint64_t index = 0;
  uint64_t stored = 0;
  uint64_t raw = 0;
  uint32_t payload_crc = 0;
};

void encodeRecordHeader(const RecordHeader& r, uint8_t* out) {
  uint8_t* p = out;
  put<uint32_t>(p, kRecordMagic);
  put<uint16_t>(p, kVersion);
  put<uint16_t>(p, r.flags);
  put<uint64_t>(p, r.index);
  put<uint64_t>(p, r.stored);
  put<uint64_t>(p, r.raw);
  put<uint32_t>(p, r.payload_crc);
  put<uint32_t>(p, crc(out, 36));
}

// Checks everything a record header can say on its own: after this its lengths are within
// the limits, so allocating them is safe.
Status decodeRecordHeader(const uint8_t* h, const std::string& where,
                          const protocol::ValidationLimits& limits, RecordHeader* out) {
  const uint8_t* p = h;
  const auto magic = get<uint32_t>(p);
  const auto version = get<uint16_t>(p);
  out->flags = get<uint16_t>(p);
  out->index = get<uint64_t>(p);
  out->stored = get<uint64_t>(p);
  out->raw = get<uint64_t>(p);
  out->payload_crc = get<uint32_t>(p);
  const auto sum = get<uint32_t>(p);
  if (magic != kRecordMagic) return makeError(where, "no record magic (torn or overwritten)");
  if (sum != crc(h, 36)) return makeError(where, "record header checksum mismatch");
  if (version != kVersion)
    return makeError(where, "record format version " + std::to_string(version) +
                                ", this build reads " + std::to_string(kVersion));
  if ((out->flags & ~kFlagZstd) != 0)
    return makeError(where, "unknown record flags " + std::to_string(out->flags));
  const uint64_t max_raw = maxRawPayload(limits);
  if (out->raw < kFixedPayloadBytes || out->raw > max_raw)
    return makeError(where + " length",
                     "decoded payload of " + std::to_string(out->raw) + " bytes, limits allow " +
                         std::to_string(kFixedPayloadBytes) + ".." + std::to_string(max_raw));
  const uint64_t max_stored = (out->flags & kFlagZstd) ? maxStoredPayload(limits) : out->raw;
  if (out->stored > max_stored)
    return makeError(where + " length", "stored payload of " + std::to_string(out->stored) +
                                            " bytes, at most " + std::to_string(max_stored) +
                                            " allowed");
  return std::nullopt;
}

// Decodes a verified raw payload; the sizes inside are checked against its length.
Status decodePayload(const uint8_t* data, size_t n, const std::string& where,
                     const protocol::ValidationLimits& limits, JournalRecord* out) {
  if (n < kFixedPayloadBytes) return makeError(where, "payload shorter than its fixed part");
  const uint8_t* p = data;
  auto& f = out->frame;
  f.uav_id = get<uint32_t>(p);
  f.seq = get<uint64_t>(p);
  f.stamp_ns = get<int64_t>(p);
  f.T_W_B = getPose(p);
  auto& c = out->camera;
  c.width = get<uint32_t>(p);
  c.height = get<uint32_t>(p);
  c.fx = get<double>(p);
  c.fy = get<double>(p);
  c.cx = get<double>(p);
  c.cy = get<double>(p);
  c.min_range_m = get<double>(p);
  c.max_range_m = get<double>(p);
  c.T_B_C = getPose(p);
  const auto w = get<uint32_t>(p);
  const auto h = get<uint32_t>(p);
  if (w > limits.max_image_side || h > limits.max_image_side)
    return makeError(where + " image", std::to_string(w) + "x" + std::to_string(h) +
                                           " exceeds max_image_side " +
                                           std::to_string(limits.max_image_side));
  const uint64_t pixels = uint64_t{w} * h;
  if (pixels > limits.max_image_pixels)
    return makeError(where + " image", std::to_string(pixels) + " pixels exceed max_image_pixels " +
                                           std::to_string(limits.max_image_pixels));
  if (kFixedPayloadBytes + 2 * pixels != n)
    return makeError(where + " image", std::to_string(w) + "x" + std::to_string(h) +
                                           " does not match the payload's " + std::to_string(n) +
                                           " bytes");
  f.image.width = w;
  f.image.height = h;
  f.image.depth_mm.resize(pixels);
  if (pixels > 0) std::memcpy(f.image.depth_mm.data(), p, 2 * pixels);
  return std::nullopt;
}

struct SegmentFile {
  uint32_t number = 0;
  fs::path path;
};

Result<std::vector<SegmentFile>> listSegments(const fs::path& journal_dir) {
  std::vector<SegmentFile> out;
  std::error_code ec;
  if (!fs::exists(journal_dir, ec)) return out;
  for (fs::directory_iterator it(journal_dir, ec), end; !ec && it != end; it.increment(ec)) {
    const uint32_t n = segmentNumber(it->path());
    if (n != 0) out.push_back({n, it->path()});
  }
  if (ec) return makeError(journal_dir.string(), "list segments: " + ec.message());
  std::sort(out.begin(), out.end(),
            [](const SegmentFile& a, const SegmentFile& b) { return a.number < b.number; });
  return out;
}

fs::path journalDir(const fs::path& dir) { return dir / "journal"; }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Reader

struct JournalReader::Impl {
  protocol::ValidationLimits limits;
  std::vector<SegmentFile> segments;
  std::vector<uint64_t> segment_sizes;
  size_t current = 0;  // segments[current] is open (fd >= 0) or next to open
  int fd = -1;
  uint64_t size = 0;
  uint64_t offset = 0;
  uint64_t expected = 0;  // next record index; 0 before the first segment header
  uint64_t from = 0;
  uint64_t bytes_before = 0;  // sizes of the segments before `current`
  bool done = false;
  std::vector<uint8_t> stored;
  std::vector<uint8_t> raw;
  ZSTD_DCtx* dctx = nullptr;
  JournalScan scan;

  ~Impl() {
    closeFd();
    if (dctx) ZSTD_freeDCtx(dctx);
  }
  void closeFd() {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }

  void fail(Error e) {
    scan.tail_error = std::move(e);
    scan.end_in_last_segment = current + 1 >= segments.size();
    uint64_t invalid = fd >= 0 ? size - std::min(size, offset) : 0;
    if (fd < 0 && current < segments.size()) invalid += segment_sizes[current];
    for (size_t i = current + 1; i < segments.size(); ++i) invalid += segment_sizes[i];
    scan.invalid_bytes = invalid;
    closeFd();
    done = true;
  }

  // Opens segments[current] and checks its header; false (and done) when it is bad or gone.
  bool openCurrent() {
    const SegmentFile& s = segments[current];
    fd = ::open(s.path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
      fail(ioError(s.path, "open segment", errno));
      return false;
    }
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
      fail(ioError(s.path, "stat segment", errno));
      return false;
    }
    size = static_cast<uint64_t>(st.st_size);
    segment_sizes[current] = size;
    offset = 0;
    auto h = readSegmentHeader(fd, s.path, size);
    if (!h) {
      fail(h.error());
      return false;
    }
    if (expected != 0 && h->first_index != expected) {
      fail(makeError(at(s.path, 0), "segment starts at index " + std::to_string(h->first_index) +
                                        ", expected " + std::to_string(expected)));
      return false;
    }
    expected = h->first_index;
    if (scan.first_index == 0) scan.first_index = expected;
    if (scan.last_index < expected - 1) scan.last_index = expected - 1;
    offset = kSegmentHeaderBytes;
    scan.end = {s.number, offset};
    scan.valid_bytes = bytes_before + offset;
    return true;
  }

  bool next(JournalRecord* out) {
    while (!done) {
      if (fd < 0) {
        if (current >= segments.size()) {
          done = true;
          return false;
        }
        if (!openCurrent()) return false;
      }
      const SegmentFile& s = segments[current];
      if (offset == size) {  // clean end of this segment
        bytes_before += size;
        closeFd();
        ++current;
        continue;
      }
      const std::string where = at(s.path, offset);
      if (size - offset < kRecordHeaderBytes) {
        fail(makeError(where,
                       "torn record header (" + std::to_string(size - offset) + " bytes left)"));
        return false;
      }
      uint8_t hb[kRecordHeaderBytes];
      if (!preadAll(fd, hb, sizeof(hb), offset)) {
        fail(ioError(s.path, "read record header", errno));
        return false;
      }
      RecordHeader h;
      if (auto e = decodeRecordHeader(hb, where, limits, &h)) {
        fail(*e);
        return false;
      }
      if (h.index != expected) {
        fail(makeError(where, "record index " + std::to_string(h.index) + ", expected " +
                                  std::to_string(expected)));
        return false;
      }
      const uint64_t left = size - offset - kRecordHeaderBytes;
      if (h.stored > left) {
        fail(makeError(where, "torn record: " + std::to_string(h.stored) +
                                  " payload bytes claimed, " + std::to_string(left) + " left"));
        return false;
      }
      stored.resize(h.stored);  // bounded by decodeRecordHeader and by the file
      if (h.stored > 0 && !preadAll(fd, stored.data(), h.stored, offset + kRecordHeaderBytes)) {
        fail(ioError(s.path, "read record payload", errno));
        return false;
      }
      if (crc(stored.data(), stored.size()) != h.payload_crc) {
        fail(makeError(where, "payload checksum mismatch"));
        return false;
      }
      if (h.index >= from) {
        const uint8_t* data = stored.data();
        size_t n = stored.size();
        if (h.flags & kFlagZstd) {
          raw.resize(h.raw);
          if (!dctx) dctx = ZSTD_createDCtx();
          const size_t r = ZSTD_decompressDCtx(dctx, raw.data(), raw.size(), data, n);
          if (ZSTD_isError(r) || r != h.raw) {
            fail(makeError(where, std::string("zstd payload: ") +
                                      (ZSTD_isError(r) ? ZSTD_getErrorName(r) : "short")));
            return false;
          }
          data = raw.data();
          n = raw.size();
        } else if (h.stored != h.raw) {
          fail(makeError(where, "uncompressed payload whose two lengths differ"));
          return false;
        }
        out->index = h.index;
        if (auto e = decodePayload(data, n, where, limits, out)) {
          fail(*e);
          return false;
        }
      }
      offset += kRecordHeaderBytes + h.stored;
      ++expected;
      ++scan.valid_records;
      scan.last_index = h.index;
      scan.end = {s.number, offset};
      scan.valid_bytes = bytes_before + offset;
      if (h.index >= from) {
        ++scan.delivered;
        return true;
      }
    }
    return false;
  }

  void seek(uint64_t index) {
    from = index;
    // Skip a closed segment when the next one's header says it starts at or before `index`.
    while (fd < 0 && current + 1 < segments.size()) {
      const SegmentFile& nxt = segments[current + 1];
      const int f = ::open(nxt.path.c_str(), O_RDONLY | O_CLOEXEC);
      if (f < 0) break;
      struct stat st {};
      bool skip = false;
      if (::fstat(f, &st) == 0) {
        auto h = readSegmentHeader(f, nxt.path, static_cast<uint64_t>(st.st_size));
        skip = h.ok() && h->first_index <= index && (expected == 0 || h->first_index >= expected);
        if (skip) {
          struct stat cur {};
          if (::stat(segments[current].path.c_str(), &cur) == 0)
            bytes_before += static_cast<uint64_t>(cur.st_size);
          expected = h->first_index;
        }
      }
      ::close(f);
      if (!skip) break;
      ++current;
    }
  }
};

JournalReader::JournalReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
JournalReader::JournalReader(JournalReader&&) noexcept = default;
JournalReader& JournalReader::operator=(JournalReader&&) noexcept = default;
JournalReader::~JournalReader() = default;

Result<JournalReader> JournalReader::open(const fs::path& dir,
                                          const protocol::ValidationLimits& limits) {
  auto segs = listSegments(journalDir(dir));
  if (!segs) return segs.error();
  auto impl = std::make_unique<Impl>();
  impl->limits = limits;
  impl->segments = std::move(segs.value());
  impl->segment_sizes.assign(impl->segments.size(), 0);
  for (size_t i = 0; i < impl->segments.size(); ++i) {
    std::error_code ec;
    const auto sz = fs::file_size(impl->segments[i].path, ec);
    impl->segment_sizes[i] = ec ? 0 : sz;
  }
  return JournalReader(std::move(impl));
}

bool JournalReader::next(JournalRecord* out) { return impl_->next(out); }
void JournalReader::seek(uint64_t index) { impl_->seek(index); }
const JournalScan& JournalReader::scan() const { return impl_->scan; }

Result<JournalScan> replay(const fs::path& dir, uint64_t from_index,
                           const std::function<Status(const JournalRecord&)>& callback,
                           const protocol::ValidationLimits& limits) {
  auto reader = JournalReader::open(dir, limits);
  if (!reader) return reader.error();
  reader->seek(from_index);
  JournalRecord rec;
  while (reader->next(&rec)) {
    if (auto e = callback(rec)) return *e;
  }
  return reader->scan();
}

Result<JournalScan> scanJournal(const fs::path& dir, const protocol::ValidationLimits& limits) {
  // From past every record: the last segment's records are verified, not decoded.
  auto reader = JournalReader::open(dir, limits);
  if (!reader) return reader.error();
  reader->seek(std::numeric_limits<uint64_t>::max());
  JournalRecord rec;
  while (reader->next(&rec)) {
  }
  return reader->scan();
}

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
