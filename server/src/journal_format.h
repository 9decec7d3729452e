// The frame journal's on-disk format (internal to server/): segment and record headers,
// payload encoding, CRCs and the file helpers the reader and the writer share. The layout
// is documented in gs/server/frame_journal.h.
#pragma once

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
#include "gs/server/frame_journal.h"

namespace gs::server::journal {

namespace fs = std::filesystem;
using protocol::Error;
using protocol::makeError;
using protocol::Result;
using protocol::Status;

static_assert(std::endian::native == std::endian::little,
              "the journal's encoding is written with memcpy: little-endian hosts only");

constexpr uint32_t kSegmentMagic = 0x534a5347;  // "GSJS" as bytes
constexpr uint32_t kRecordMagic = 0x524a5347;   // "GSJR" as bytes
constexpr uint16_t kVersion = 1;
constexpr uint16_t kFlagZstd = 1;
constexpr size_t kSegmentHeaderBytes = 24;
constexpr size_t kRecordHeaderBytes = 40;
// uav_id, seq, stamp, pose, camera (w, h, 6 f64, pose), width, height.
constexpr size_t kFixedPayloadBytes = 4 + 8 + 8 + 56 + (8 + 48 + 56) + 8;

inline uint32_t crc(const void* data, size_t n, uint32_t seed = 0) {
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
inline void put(uint8_t*& p, T v) {
  std::memcpy(p, &v, sizeof(T));
  p += sizeof(T);
}
template <typename T>
inline T get(const uint8_t*& p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  p += sizeof(T);
  return v;
}

inline void putPose(uint8_t*& p, const protocol::Pose& pose) {
  for (int i = 0; i < 3; ++i) put<double>(p, pose.translation[i]);
  put<double>(p, pose.rotation.w());
  put<double>(p, pose.rotation.x());
  put<double>(p, pose.rotation.y());
  put<double>(p, pose.rotation.z());
}
inline protocol::Pose getPose(const uint8_t*& p) {
  protocol::Pose pose;
  for (int i = 0; i < 3; ++i) pose.translation[i] = get<double>(p);
  const double w = get<double>(p), x = get<double>(p), y = get<double>(p), z = get<double>(p);
  pose.rotation = Eigen::Quaterniond(w, x, y, z);
  return pose;
}

inline uint64_t maxRawPayload(const protocol::ValidationLimits& limits) {
  const uint64_t side = limits.max_image_side;
  return kFixedPayloadBytes + 2 * std::min(side * side, limits.max_image_pixels);
}
inline uint64_t maxStoredPayload(const protocol::ValidationLimits& limits) {
  return ZSTD_compressBound(maxRawPayload(limits));
}

inline std::string segmentName(uint32_t number) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06u.seg", number);
  return buf;
}

// The segment number of a file name like 000012.seg; 0 when it is not a segment.
inline uint32_t segmentNumber(const fs::path& p) {
  const std::string name = p.filename().string();
  if (name.size() < 10 || name.size() > 14 || name.substr(name.size() - 4) != ".seg") return 0;
  uint64_t n = 0;
  for (size_t i = 0; i + 4 < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9') return 0;
    n = n * 10 + static_cast<uint64_t>(name[i] - '0');
  }
  return n > 0 && n <= std::numeric_limits<uint32_t>::max() ? static_cast<uint32_t>(n) : 0;
}

inline std::string errnoText(int err) {
  return std::error_code(err, std::generic_category()).message();
}

inline Error ioError(const fs::path& p, const std::string& what, int err) {
  return makeError(p.string(), what + ": " + errnoText(err));
}

inline std::string at(const fs::path& p, uint64_t offset) {
  return p.string() + " @" + std::to_string(offset);
}

// Reads exactly n bytes at offset; false on a short read.
inline bool preadAll(int fd, void* buf, size_t n, uint64_t offset) {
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

inline Status syncDir(const fs::path& dir) {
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

inline void encodeSegmentHeader(uint64_t first_index, uint8_t* out) {
  uint8_t* p = out;
  put<uint32_t>(p, kSegmentMagic);
  put<uint16_t>(p, kVersion);
  put<uint16_t>(p, 0);
  put<uint64_t>(p, first_index);
  put<uint32_t>(p, 0);
  put<uint32_t>(p, crc(out, 20));
}

// Reads and checks a segment header; the error names the file.
inline Result<SegmentHeader> readSegmentHeader(int fd, const fs::path& path, uint64_t file_size) {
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

inline void encodeRecordHeader(const RecordHeader& r, uint8_t* out) {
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
inline Status decodeRecordHeader(const uint8_t* h, const std::string& where,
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
inline Status decodePayload(const uint8_t* data, size_t n, const std::string& where,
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

inline Result<std::vector<SegmentFile>> listSegments(const fs::path& journal_dir) {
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

inline fs::path journalDir(const fs::path& dir) { return dir / "journal"; }

}  // namespace gs::server::journal
