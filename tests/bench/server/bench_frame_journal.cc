// Frame journal cost (issue 22, item 4 acceptance: "integration throughput with the journal on
// vs off (ratio, same run) and disk bytes per frame").
//   BM_Append         one thread appends 752x434 uint16 frames, not waiting for durability:
//                     the transport thread's cost. frames/s, MB/s (raw depth), disk B/frame.
//   BM_AppendAcked    append + waitDurable, as a frame is acked only once journaled; 1 and 3
//                     threads (3 UAVs) to show what group commit shares.
//   BM_IntegrateJournal  Mapper::integrate of the same 16 frames into a fresh map, alternating
//                     a pass without and a pass with a journal append (kGroup) before each
//                     integrate, serially on one thread (the worst case: gsd appends on the
//                     transport thread, integrates on the pipeline's); counters give both ms
//                     per frame and the throughput ratio on/off.
// Frames: analytic scene (tests/mapping/analytic_scene.h) with the simulator's stereo noise,
// sigma(z) = e_d z^2 / (f B) with e_d = 0.1 px, B = 0.11 m, divided by 3 for its 3x3 smoothing;
// noise-free renders would flatter zstd.
// Measured (2 shared cores, load ~5, virtio disk; run-to-run spread ~±30 % on the append rows):
//   append, raw: never 1061/s (0.47 ms CPU), group 1007/s, every_record 226/s (fdatasync ~4 ms);
//   zstd-1: 0.67 of raw on disk (437 kB vs 653 kB a frame) for +1.4 ms CPU a frame;
//   acked (append + waitDurable), 1 / 3 threads: group 229 / 413 /s, every_record 232 / 528 /s;
//   Mapper::integrate (with hits, mesh, ISE, collision; 0.15 m voxels) ~80 ms a frame ray-cast,
//   ~49 ms projective: journal on / off throughput 0.98-1.04, i.e. within the noise.
#include <benchmark/benchmark.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <vector>

#include "analytic_scene.h"
#include "gs/mapping/mapper.h"
#include "gs/server/frame_journal.h"

namespace {

namespace fs = std::filesystem;
using gs::server::FrameJournal;
using gs::server::JournalConfig;
using Policy = JournalConfig::FsyncPolicy;
using Compression = JournalConfig::Compression;
using Clock = std::chrono::steady_clock;

constexpr int kW = 752, kH = 434;
constexpr double kFx = 376.0, kMinRange = 1.6, kMaxRange = 8.0;

struct Frame {
  gs::protocol::DepthFrame msg;  // what the journal stores
  Eigen::Isometry3d T_W_C;
};

gs::protocol::CameraModel camera() {
  gs::protocol::CameraModel c;
  c.width = kW;
  c.height = kH;
  c.fx = c.fy = kFx;
  c.cx = kW / 2.0;
  c.cy = kH / 2.0;
  c.min_range_m = kMinRange;
  c.max_range_m = kMaxRange;
  return c;  // T_B_C = identity: the frame's body pose is the camera pose
}

const std::vector<Frame>& frames() {
  static const std::vector<Frame> out = [] {
    gs::mapping::testing::AnalyticScene s;
    s.planes.push_back({Eigen::Vector3d(0, 0, 1), 0.0});
    s.boxes.push_back({Eigen::Vector3d(-6, -4, 0), Eigen::Vector3d(6, 4, 9)});
    for (int i = 0; i < 6; ++i) {
      const double x = -5 + 2.0 * i;
      s.boxes.push_back({Eigen::Vector3d(x, 5.5, 0), Eigen::Vector3d(x + 0.1, 5.6, 5)});
    }
    const gs::mapping::CameraIntrinsics k{kFx, kFx, kW / 2.0, kH / 2.0, kMinRange, kMaxRange};
    std::mt19937_64 rng(3);
    std::normal_distribution<double> n01(0.0, 1.0);
    std::vector<Frame> fs;
    constexpr int kN = 16;
    for (int i = 0; i < kN; ++i) {
      const double a = 2 * M_PI * i / kN;
      const Eigen::Vector3d eye(11 * std::cos(a), 9 * std::sin(a), 2.0 + (i % 3));
      const Eigen::Vector3d target(6 * std::cos(a), 4 * std::sin(a), 3.0);
      gs::mapping::testing::RenderedFrame r;
      const Eigen::Isometry3d T = gs::mapping::testing::lookAt(eye, target);
      gs::mapping::testing::render(s, T, k, kW, kH, &r);
      Frame f;
      f.T_W_C = T;
      f.msg.uav_id = static_cast<uint32_t>(i % 3);
      f.msg.seq = static_cast<uint64_t>(i + 1);
      f.msg.stamp_ns = int64_t{i} * 200'000'000;
      f.msg.T_W_B = gs::protocol::Pose::fromIsometry(T);
      f.msg.image.width = kW;
      f.msg.image.height = kH;
      f.msg.image.depth_mm.resize(size_t{kW} * kH);
      for (size_t p = 0; p < r.depth_m.size(); ++p) {
        const double z = r.depth_m[p];
        if (!(z > 0)) continue;
        const double sigma = 0.1 * z * z / (kFx * 0.11) / 3.0;
        const double noisy = z + sigma * n01(rng);
        f.msg.image.depth_mm[p] =
            static_cast<uint16_t>(std::clamp(std::lround(noisy * 1000.0), 1L, 65535L));
      }
      fs.push_back(std::move(f));
    }
    return fs;
  }();
  return out;
}

fs::path benchDir(const char* name) {
  const char* env = std::getenv("GS_JOURNAL_BENCH_DIR");
  const fs::path base = env ? fs::path(env) : fs::current_path() / "bench_frame_journal.tmp";
  const fs::path dir = base / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

JournalConfig config(const fs::path& dir, Policy p, Compression c) {
  JournalConfig cfg;
  cfg.dir = dir;
  cfg.fsync = p;
  cfg.compression = c;
  return cfg;
}

const char* policyName(Policy p) {
  switch (p) {
    case Policy::kNever:
      return "never";
    case Policy::kEveryRecord:
      return "every_record";
    case Policy::kGroup:
      return "group";
  }
  return "?";
}

void setCounters(benchmark::State& state, uint64_t frames_done, uint64_t disk_bytes) {
  const double raw = double{kW} * kH * 2.0;
  state.SetItemsProcessed(static_cast<int64_t>(frames_done));
  state.SetBytesProcessed(static_cast<int64_t>(frames_done * raw));
  state.counters["disk_B_per_frame"] =
      frames_done ? static_cast<double>(disk_bytes) / static_cast<double>(frames_done) : 0.0;
  state.counters["disk_vs_raw"] =
      frames_done ? static_cast<double>(disk_bytes) / (frames_done * raw) : 0.0;
}

void BM_Append(benchmark::State& state) {
  const auto policy = static_cast<Policy>(state.range(0));
  const auto compression = static_cast<Compression>(state.range(1));
  const auto& fs = frames();
  const auto cam = camera();
  const fs::path dir = benchDir("append");
  uint64_t done = 0, disk = 0;
  {
    auto j = FrameJournal::open(config(dir, policy, compression));
    if (!j) {
      state.SkipWithError(j.error().message().c_str());
      return;
    }
    for (auto _ : state) {
      auto r = (*j)->append(fs[done % fs.size()].msg, cam);
      if (!r) {
        state.SkipWithError(r.error().message().c_str());
        break;
      }
      ++done;
    }
    (*j)->flush();  // after the timed loop
    disk = (*j)->bytesOnDisk();
  }
  setCounters(state, done, disk);
  state.SetLabel(std::string(policyName(policy)) +
                 (compression == Compression::kZstd ? " zstd-1" : " raw"));
  fs::remove_all(dir);
}
// 400 frames = 260 MB a run: bounded disk use whatever the policy's speed.
BENCHMARK(BM_Append)
    ->ArgNames({"policy", "zstd"})
    ->ArgsProduct({{static_cast<int>(Policy::kNever), static_cast<int>(Policy::kGroup),
                    static_cast<int>(Policy::kEveryRecord)},
                   {0, 1}})
    ->Iterations(400)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

std::unique_ptr<FrameJournal> g_shared;

void BM_AppendAcked(benchmark::State& state) {
  const auto policy = static_cast<Policy>(state.range(0));
  const auto& fs = frames();
  const auto cam = camera();
  static fs::path dir;
  if (state.thread_index() == 0) {
    dir = benchDir("acked");
    auto j = FrameJournal::open(config(dir, policy, Compression::kNone));
    if (!j)
      state.SkipWithError(j.error().message().c_str());
    else
      g_shared = std::move(j.value());
  }
  uint64_t done = 0;
  for (auto _ : state) {
    if (!g_shared) break;
    auto r = g_shared->append(fs[(done + state.thread_index()) % fs.size()].msg, cam);
    if (!r || !g_shared->waitDurable(r.value(), std::chrono::seconds(10))) {
      state.SkipWithError("append or waitDurable failed");
      break;
    }
    ++done;
  }
  state.SetItemsProcessed(static_cast<int64_t>(done));
  state.SetLabel(policyName(policy));
  if (state.thread_index() == 0) {
    g_shared.reset();
    fs::remove_all(dir);
  }
}
BENCHMARK(BM_AppendAcked)
    ->ArgName("policy")
    ->Arg(static_cast<int>(Policy::kNever))
    ->Arg(static_cast<int>(Policy::kGroup))
    ->Arg(static_cast<int>(Policy::kEveryRecord))
    ->Threads(1)
    ->Threads(3)
    ->Iterations(150)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

gs::mapping::Mapper::Config mapperConfig(bool projective) {
  gs::mapping::Mapper::Config c;
  c.layer.voxel_size = 0.15;
  c.integrator.max_ray_length = kMaxRange;
  c.integrator.projective = projective;
  c.collision.max_distance = 1.0 + 2.0 * 0.15 + 0.5;
  c.hit_obstacles = true;
  return c;
}

// ms per frame of one pass over the frames into a fresh map, journaling each first if j.
double integratePass(bool projective, FrameJournal* j) {
  gs::mapping::Mapper m(mapperConfig(projective));
  const auto cam = camera();
  const auto t0 = Clock::now();
  for (const auto& f : frames()) {
    if (j && !j->append(f.msg, cam)) std::abort();
    gs::mapping::DepthFrame df;
    df.width = kW;
    df.height = kH;
    df.depth_mm = f.msg.image.depth_mm;
    df.intrinsics = {cam.fx, cam.fy, cam.cx, cam.cy, cam.min_range_m, cam.max_range_m};
    df.T_W_C = f.T_W_C;
    benchmark::DoNotOptimize(m.integrate(df));
  }
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return ms / static_cast<double>(frames().size());
}

void BM_IntegrateJournal(benchmark::State& state) {
  const bool projective = state.range(0) != 0;
  const auto policy = static_cast<Policy>(state.range(1));
  const fs::path dir = benchDir("integrate");
  auto j = FrameJournal::open(config(dir, policy, Compression::kNone));
  if (!j) {
    state.SkipWithError(j.error().message().c_str());
    return;
  }
  integratePass(projective, nullptr);  // warm-up: page in the map's allocations once
  double off = 0, on = 0;
  int passes = 0;
  for (auto _ : state) {
    off += integratePass(projective, nullptr);
    on += integratePass(projective, j->get());
    ++passes;
  }
  (*j)->flush();
  state.counters["off_ms_per_frame"] = off / passes;
  state.counters["on_ms_per_frame"] = on / passes;
  state.counters["throughput_on_vs_off"] = off / on;
  state.counters["disk_B_per_frame"] =
      static_cast<double>((*j)->bytesOnDisk()) / static_cast<double>((*j)->lastIndex());
  state.SetLabel(std::string(projective ? "projective" : "ray-cast") + ", journal " +
                 policyName(policy));
  j.value().reset();
  fs::remove_all(dir);
}
BENCHMARK(BM_IntegrateJournal)
    ->ArgNames({"projective", "policy"})
    ->ArgsProduct({{0, 1}, {static_cast<int>(Policy::kGroup)}})
    ->Iterations(5)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
