// FrameJournal: round trips across segments, reopen, torn and damaged tails, fsync policies,
// concurrent appends, and lengths from bad bytes that must never be allocated.
#include "gs/server/frame_journal.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <map>
#include <new>
#include <random>
#include <set>
#include <thread>

#include <zlib.h>

// The replacement operator delete frees what the replacement operator new took with malloc;
// GCC cannot see that they pair up.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

// Largest single allocation while tracking is on: a length read from bad bytes must never
// reach the allocator.
namespace {
std::atomic<bool> g_track_alloc{false};
std::atomic<size_t> g_max_alloc{0};
}  // namespace

void* operator new(size_t n) {
  if (g_track_alloc.load(std::memory_order_relaxed)) {
    size_t prev = g_max_alloc.load(std::memory_order_relaxed);
    while (n > prev && !g_max_alloc.compare_exchange_weak(prev, n)) {
    }
  }
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }

namespace gs::server {
namespace {

namespace fs = std::filesystem;
using Policy = JournalConfig::FsyncPolicy;

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "gs_journal_XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

protocol::CameraModel camera(uint32_t w, uint32_t h) {
  protocol::CameraModel c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = 376.0;
  c.cx = w / 2.0;
  c.cy = h / 2.0;
  c.min_range_m = 1.6;
  c.max_range_m = 8.0;
  c.T_B_C.translation = Eigen::Vector3d(0.1, 0.0, -0.05);
  c.T_B_C.rotation = Eigen::Quaterniond(0.5, -0.5, 0.5, -0.5);
  return c;
}

protocol::DepthFrame frame(uint32_t uav, uint64_t seq, uint32_t w, uint32_t h) {
  std::mt19937_64 rng(seq * 977 + uav);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  protocol::DepthFrame f;
  f.uav_id = uav;
  f.seq = seq;
  f.stamp_ns = static_cast<int64_t>(seq) * 200'000'000 + uav;
  f.T_W_B.translation = Eigen::Vector3d(u(rng), u(rng), u(rng));
  f.T_W_B.rotation = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
  f.image.width = w;
  f.image.height = h;
  f.image.depth_mm.resize(size_t{w} * h);
  for (auto& d : f.image.depth_mm) d = static_cast<uint16_t>(rng() % 9000);
  return f;
}

constexpr uint32_t kW = 64, kH = 48;  // ~6.4 kB records

JournalConfig config(const fs::path& dir, Policy policy = Policy::kNever) {
  JournalConfig c;
  c.dir = dir;
  c.segment_bytes = 20'000;  // 3 records a segment
  c.fsync = policy;
  c.group_interval = std::chrono::milliseconds(5);
  c.group_records = 4;
  return c;
}

std::vector<JournalRecord> readAll(const fs::path& dir, uint64_t from = 1,
                                   JournalScan* scan = nullptr) {
  std::vector<JournalRecord> out;
  auto r = replay(dir, from, [&](const JournalRecord& rec) -> protocol::Status {
    out.push_back(rec);
    return std::nullopt;
  });
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message());
  if (scan && r.ok()) *scan = r.value();
  return out;
}

std::vector<fs::path> segments(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir / "journal")) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void writeBytes(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}

// Appends n frames (uav 1, seq 1..n) and closes the journal.
void writeJournal(const JournalConfig& c, int n) {
  auto j = FrameJournal::open(c);
  ASSERT_TRUE(j.ok()) << j.error().message();
  for (int i = 1; i <= n; ++i) {
    auto idx = (*j)->append(frame(1, static_cast<uint64_t>(i), kW, kH), camera(kW, kH));
    ASSERT_TRUE(idx.ok()) << idx.error().message();
    ASSERT_EQ(idx.value(), static_cast<uint64_t>(i));
  }
}

TEST(FrameJournal, RoundTripAcrossSegments) {
  for (auto compression : {JournalConfig::Compression::kNone, JournalConfig::Compression::kZstd}) {
    TempDir dir;
    JournalConfig c = config(dir.path());
    c.compression = compression;
    writeJournal(c, 60);
    EXPECT_GE(segments(dir.path()).size(), 15u);
    JournalScan scan;
    const auto recs = readAll(dir.path(), 1, &scan);
    ASSERT_EQ(recs.size(), 60u);
    for (size_t i = 0; i < recs.size(); ++i) {
      EXPECT_EQ(recs[i].index, i + 1);
      EXPECT_EQ(recs[i].frame, frame(1, i + 1, kW, kH));
      EXPECT_EQ(recs[i].camera, camera(kW, kH));
    }
    EXPECT_FALSE(scan.tail_error);
    EXPECT_EQ(scan.last_index, 60u);
    EXPECT_EQ(scan.valid_records, 60u);
    EXPECT_EQ(scan.invalid_bytes, 0u);

    // From the middle: earlier segments are skipped by their headers.
    const auto tail = readAll(dir.path(), 37, &scan);
    ASSERT_EQ(tail.size(), 24u);
    EXPECT_EQ(tail.front().index, 37u);
    EXPECT_EQ(tail.front().frame, frame(1, 37, kW, kH));
    EXPECT_EQ(scan.delivered, 24u);
    EXPECT_LT(scan.valid_records, 60u);
  }
}

TEST(FrameJournal, ReopenContinuesIndex) {
  TempDir dir;
  writeJournal(config(dir.path()), 10);
  {
    auto j = FrameJournal::open(config(dir.path()));
    ASSERT_TRUE(j.ok()) << j.error().message();
    EXPECT_EQ((*j)->lastIndex(), 10u);
    EXPECT_EQ((*j)->durableIndex(), 10u);
    EXPECT_FALSE((*j)->recovered().tail_error);
    for (uint64_t s = 11; s <= 15; ++s) {
      auto idx = (*j)->append(frame(1, s, kW, kH), camera(kW, kH));
      ASSERT_TRUE(idx.ok());
      EXPECT_EQ(idx.value(), s);
    }
  }
  const auto recs = readAll(dir.path());
  ASSERT_EQ(recs.size(), 15u);
  for (size_t i = 0; i < recs.size(); ++i) EXPECT_EQ(recs[i].frame.seq, i + 1);
}

TEST(FrameJournal, EmptyJournal) {
  TempDir dir;
  JournalScan scan;
  EXPECT_TRUE(readAll(dir.path(), 1, &scan).empty());
  EXPECT_EQ(scan.last_index, 0u);
  auto j = FrameJournal::open(config(dir.path()));
  ASSERT_TRUE(j.ok());
  EXPECT_EQ((*j)->lastIndex(), 0u);
  EXPECT_EQ((*j)->durableIndex(), 0u);
}

// Where each record ends: (segment file index, offset) after record i, from a full read.
struct Layout {
  std::vector<fs::path> files;
  std::vector<std::pair<size_t, uint64_t>> ends;  // per record, 0-based
  std::vector<uint64_t> starts;                   // offset of each record in its segment
};
Layout layout(const fs::path& dir) {
  Layout l;
  l.files = segments(dir);
  auto reader = JournalReader::open(dir);
  EXPECT_TRUE(reader.ok());
  JournalRecord rec;
  uint64_t prev_end = 24;
  uint32_t prev_seg = 0;
  while (reader->next(&rec)) {
    const auto end = reader->scan().end;
    const uint64_t start = end.segment == prev_seg ? prev_end : 24;
    l.ends.push_back({end.segment - 1, end.offset});
    l.starts.push_back(start);
    prev_end = end.offset;
    prev_seg = end.segment;
  }
  return l;
}

// Copies src's journal into dst.
void copyJournal(const fs::path& src, const fs::path& dst) {
  fs::remove_all(dst / "journal");
  fs::create_directories(dst);
  fs::copy(src / "journal", dst / "journal", fs::copy_options::recursive);
}

// After damage at (last segment, pos), the valid records are those ending at or before pos.
uint64_t validBefore(const Layout& l, uint64_t pos) {
  const size_t last = l.files.size() - 1;
  uint64_t n = 0;
  for (size_t i = 0; i < l.ends.size(); ++i) {
    if (l.ends[i].first < last || l.ends[i].second <= pos)
      n = i + 1;
    else
      break;
  }
  return n;
}

// Reopens after damage: the journal continues right after the valid prefix.
void expectReopenAppendsAfter(const fs::path& dir, uint64_t valid) {
  {
    auto j = FrameJournal::open(config(dir));
    ASSERT_TRUE(j.ok()) << j.error().message();
    EXPECT_EQ((*j)->lastIndex(), valid);
    auto idx = (*j)->append(frame(2, 999, kW, kH), camera(kW, kH));
    ASSERT_TRUE(idx.ok()) << idx.error().message();
    EXPECT_EQ(idx.value(), valid + 1);
  }
  JournalScan scan;
  const auto recs = readAll(dir, 1, &scan);
  ASSERT_EQ(recs.size(), valid + 1);
  EXPECT_FALSE(scan.tail_error) << scan.tail_error->message();
  for (uint64_t i = 0; i < valid; ++i) EXPECT_EQ(recs[i].frame, frame(1, i + 1, kW, kH));
  EXPECT_EQ(recs.back().frame, frame(2, 999, kW, kH));
}

TEST(FrameJournal, TornTailAtRandomOffsets) {
  TempDir base;
  writeJournal(config(base.path()), 14);  // 5 segments, the last one partly filled
  const Layout l = layout(base.path());
  ASSERT_EQ(l.ends.size(), 14u);
  const uint64_t last_size = fs::file_size(l.files.back());
  std::mt19937 rng(7);
  std::vector<uint64_t> cuts = {0, 1, 23, 24, 25, 63, 64, last_size - 1};
  for (int i = 0; i < 24; ++i) cuts.push_back(rng() % last_size);
  for (const uint64_t cut : cuts) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    TempDir dir;
    copyJournal(base.path(), dir.path());
    const fs::path last = segments(dir.path()).back();
    fs::resize_file(last, cut);
    const uint64_t valid = validBefore(l, cut);
    JournalScan scan;
    const auto recs = readAll(dir.path(), 1, &scan);
    ASSERT_EQ(recs.size(), valid);
    EXPECT_EQ(scan.last_index, valid);
    for (uint64_t k = 0; k < valid; ++k) EXPECT_EQ(recs[k].frame, frame(1, k + 1, kW, kH));
    const bool on_boundary = cut == 24 || (valid > 0 && l.ends[valid - 1].second == cut &&
                                           l.ends[valid - 1].first == l.files.size() - 1);
    EXPECT_EQ(scan.tail_error.has_value(), !on_boundary);
    if (scan.tail_error) {
      EXPECT_NE(scan.tail_error->field.find(last.filename().string()), std::string::npos)
          << scan.tail_error->message();
      EXPECT_TRUE(scan.end_in_last_segment);
    }
    expectReopenAppendsAfter(dir.path(), valid);
  }
}

TEST(FrameJournal, FlippedBytesInLastSegment) {
  TempDir base;
  writeJournal(config(base.path()), 14);
  const Layout l = layout(base.path());
  const std::string original = bytes(l.files.back());
  std::mt19937 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const uint64_t pos = rng() % original.size();
    const auto mask = static_cast<char>(1 + rng() % 255);
    SCOPED_TRACE("flip at " + std::to_string(pos));
    TempDir dir;
    copyJournal(base.path(), dir.path());
    std::string damaged = original;
    damaged[pos] = static_cast<char>(damaged[pos] ^ mask);
    writeBytes(segments(dir.path()).back(), damaged);
    // Every record that ends at or before the flipped byte is intact; the one holding it not.
    const uint64_t valid = validBefore(l, pos);
    JournalScan scan;
    const auto recs = readAll(dir.path(), 1, &scan);
    ASSERT_EQ(recs.size(), valid);
    ASSERT_TRUE(scan.tail_error);
    EXPECT_TRUE(scan.end_in_last_segment);
    EXPECT_GT(scan.invalid_bytes, 0u);
    expectReopenAppendsAfter(dir.path(), valid);
  }
}

TEST(FrameJournal, DamageBeforeLastSegment) {
  TempDir dir;
  writeJournal(config(dir.path()), 14);  // segments start at 1, 4, 7, 10, 13
  const auto files = segments(dir.path());
  ASSERT_EQ(files.size(), 5u);
  const std::string seg2 = bytes(files[1]);
  std::string s = seg2;
  s[200] = static_cast<char>(s[200] ^ 0x40);  // record 4's payload
  writeBytes(files[1], s);
  JournalScan scan;
  const auto recs = readAll(dir.path(), 1, &scan);
  EXPECT_EQ(recs.size(), 3u);
  ASSERT_TRUE(scan.tail_error);
  EXPECT_FALSE(scan.end_in_last_segment);
  EXPECT_NE(scan.tail_error->field.find("000002.seg"), std::string::npos);
  {
    // open() reads the last segment's records only: it starts; replay reports the damage.
    auto j = FrameJournal::open(config(dir.path()));
    ASSERT_TRUE(j.ok()) << j.error().message();
    EXPECT_EQ((*j)->lastIndex(), 14u);
  }
  writeBytes(files[1], seg2);

  // A damaged segment header is seen by open(), which refuses it.
  std::string h = bytes(files[2]);
  h[10] = static_cast<char>(h[10] ^ 1);
  writeBytes(files[2], h);
  auto refused = FrameJournal::open(config(dir.path()));
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message().find("000003.seg"), std::string::npos)
      << refused.error().message();
  JournalConfig c = config(dir.path());
  c.truncate_corrupt = true;
  auto cut = FrameJournal::open(c);
  ASSERT_TRUE(cut.ok()) << cut.error().message();
  EXPECT_EQ((*cut)->lastIndex(), 6u);
  EXPECT_EQ(segments(dir.path()).size(), 2u);
}

TEST(FrameJournal, FsyncPoliciesGiveSameRecords) {
  std::map<Policy, std::vector<std::string>> files;
  for (Policy p : {Policy::kNever, Policy::kEveryRecord, Policy::kGroup}) {
    TempDir dir;
    {
      auto j = FrameJournal::open(config(dir.path(), p));
      ASSERT_TRUE(j.ok());
      std::vector<uint64_t> seen;
      (*j)->onDurable([&](uint64_t d) { seen.push_back(d); });
      for (uint64_t s = 1; s <= 20; ++s) {
        auto idx = (*j)->append(frame(3, s, kW, kH), camera(kW, kH));
        ASSERT_TRUE(idx.ok());
        if (p == Policy::kEveryRecord || p == Policy::kNever) {
          EXPECT_GE((*j)->durableIndex(), idx.value());
        }
      }
      EXPECT_TRUE((*j)->waitDurable(20, std::chrono::seconds(5)));
      EXPECT_EQ((*j)->durableIndex(), 20u);
      EXPECT_FALSE((*j)->flush());
      EXPECT_FALSE((*j)->waitDurable(21, std::chrono::milliseconds(1)));
      j.value().reset();  // joins the flusher, which may still be in the callback
      ASSERT_FALSE(seen.empty());
      EXPECT_EQ(seen.back(), 20u);
      EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
    }
    const auto recs = readAll(dir.path());
    ASSERT_EQ(recs.size(), 20u);
    for (size_t i = 0; i < recs.size(); ++i) EXPECT_EQ(recs[i].frame, frame(3, i + 1, kW, kH));
    for (const auto& f : segments(dir.path())) files[p].push_back(bytes(f));
  }
  EXPECT_EQ(files[Policy::kNever], files[Policy::kEveryRecord]);
  EXPECT_EQ(files[Policy::kNever], files[Policy::kGroup]);
}

TEST(FrameJournal, ConcurrentAppendsEachRecordOnce) {
  for (Policy p : {Policy::kGroup, Policy::kEveryRecord}) {
    TempDir dir;
    constexpr int kThreads = 4, kPerThread = 40;
    std::vector<std::vector<uint64_t>> indices(kThreads);
    {
      JournalConfig c = config(dir.path(), p);
      c.segment_bytes = 50'000;
      auto j = FrameJournal::open(c);
      ASSERT_TRUE(j.ok());
      std::vector<std::thread> threads;
      for (int t = 0; t < kThreads; ++t) {
        threads.emplace_back([&, t] {
          for (int i = 1; i <= kPerThread; ++i) {
            auto idx = (*j)->append(
                frame(static_cast<uint32_t>(t), static_cast<uint64_t>(i), kW, kH), camera(kW, kH));
            if (!idx.ok()) return;
            // Acked only once durable, as a transport thread would.
            if (!(*j)->waitDurable(idx.value(), std::chrono::seconds(10))) return;
            indices[static_cast<size_t>(t)].push_back(idx.value());
          }
        });
      }
      for (auto& th : threads) th.join();
      EXPECT_EQ((*j)->durableIndex(), uint64_t{kThreads} * kPerThread);
    }
    std::set<uint64_t> all;
    for (const auto& v : indices) {
      ASSERT_EQ(v.size(), size_t{kPerThread});
      EXPECT_TRUE(std::is_sorted(v.begin(), v.end()));
      all.insert(v.begin(), v.end());
    }
    EXPECT_EQ(all.size(), size_t{kThreads} * kPerThread);
    EXPECT_EQ(*all.begin(), 1u);
    EXPECT_EQ(*all.rbegin(), uint64_t{kThreads} * kPerThread);

    JournalScan scan;
    const auto recs = readAll(dir.path(), 1, &scan);
    ASSERT_EQ(recs.size(), size_t{kThreads} * kPerThread);
    EXPECT_FALSE(scan.tail_error);
    std::map<uint32_t, uint64_t> last_seq;
    std::set<std::pair<uint32_t, uint64_t>> seen;
    for (const auto& r : recs) {
      EXPECT_TRUE(seen.insert({r.frame.uav_id, r.frame.seq}).second);
      EXPECT_GT(r.frame.seq, last_seq[r.frame.uav_id]);  // per thread in append order
      last_seq[r.frame.uav_id] = r.frame.seq;
      EXPECT_EQ(r.frame, frame(r.frame.uav_id, r.frame.seq, kW, kH));
    }
  }
}

// A record header whose (checksummed) length fields claim `claimed` bytes.
std::string forgedRecord(uint64_t claimed, uint64_t index) {
  std::string h(40, '\0');
  auto* p = reinterpret_cast<unsigned char*>(h.data());
  const uint32_t magic = 0x524a5347;
  const uint16_t version = 1, flags = 0;
  std::memcpy(p, &magic, 4);
  std::memcpy(p + 4, &version, 2);
  std::memcpy(p + 6, &flags, 2);
  std::memcpy(p + 8, &index, 8);
  std::memcpy(p + 16, &claimed, 8);
  std::memcpy(p + 24, &claimed, 8);
  const uint32_t sum = static_cast<uint32_t>(crc32(0, p, 36));
  std::memcpy(p + 36, &sum, 4);
  return h;
}

TEST(FrameJournal, HugeLengthRefusedWithoutAllocating) {
  for (const uint64_t claimed : {uint64_t{1} << 40, uint64_t{6} << 20}) {
    SCOPED_TRACE(claimed);
    TempDir dir;
    writeJournal(config(dir.path()), 2);
    const fs::path last = segments(dir.path()).back();
    writeBytes(last, bytes(last) + forgedRecord(claimed, 3) + std::string(1000, 'x'));
    g_max_alloc = 0;
    g_track_alloc = true;
    JournalScan scan;
    const auto recs = readAll(dir.path(), 1, &scan);
    g_track_alloc = false;
    EXPECT_EQ(recs.size(), 2u);
    ASSERT_TRUE(scan.tail_error);
    EXPECT_GE(g_max_alloc.load(), size_t{2} * kW * kH);  // tracking saw the valid records
    EXPECT_LT(g_max_alloc.load(), size_t{1} << 20) << scan.tail_error->message();
    // 2^40 is beyond the image limits; 6 MiB is within them but beyond the file.
    if (claimed == uint64_t{1} << 40) {
      EXPECT_NE(scan.tail_error->message().find("limits allow"), std::string::npos)
          << scan.tail_error->message();
    } else {
      EXPECT_NE(scan.tail_error->message().find("torn record"), std::string::npos)
          << scan.tail_error->message();
    }
    expectReopenAppendsAfter(dir.path(), 2);
  }
}

TEST(FrameJournal, AppendRefusesInconsistentImage) {
  TempDir dir;
  auto j = FrameJournal::open(config(dir.path()));
  ASSERT_TRUE(j.ok());
  auto f = frame(1, 1, kW, kH);
  f.image.depth_mm.pop_back();
  auto r = (*j)->append(f, camera(kW, kH));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "image.depth_mm");
  f.image.width = 5000;
  EXPECT_FALSE((*j)->append(f, camera(kW, kH)).ok());
  EXPECT_EQ((*j)->lastIndex(), 0u);
}

TEST(FrameJournal, DropBeforeKeepsIndexAndTail) {
  TempDir dir;
  writeJournal(config(dir.path()), 14);  // segments start at 1, 4, 7, 10, 13
  {
    auto j = FrameJournal::open(config(dir.path()));
    ASSERT_TRUE(j.ok());
    auto dropped = (*j)->dropBefore(8);
    ASSERT_TRUE(dropped.ok());
    EXPECT_EQ(dropped.value(), 2u);  // 1..3 and 4..6; 7..9 holds 8
    EXPECT_EQ(segments(dir.path()).size(), 3u);
  }
  const auto recs = readAll(dir.path(), 8);
  ASSERT_EQ(recs.size(), 7u);
  EXPECT_EQ(recs.front().index, 8u);
  auto j = FrameJournal::open(config(dir.path()));
  ASSERT_TRUE(j.ok());
  EXPECT_EQ((*j)->lastIndex(), 14u);
  auto all = (*j)->dropBefore(1000);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(segments(dir.path()).size(), 1u);  // the one being written stays
  auto idx = (*j)->append(frame(1, 15, kW, kH), camera(kW, kH));
  ASSERT_TRUE(idx.ok());
  EXPECT_EQ(idx.value(), 15u);
}

}  // namespace
}  // namespace gs::server
