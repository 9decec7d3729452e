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

}  // namespace gs::server
