// Depth frames per second on the power plant (real mesh when the scene directory has it, else
// the built-in one) on 1 and 2 threads, noise and smoothing on (as in a mission) and exact
// (the peer); gs-eval wall time on the power plant at 0.3 m.
// Run: bench_sim_clients --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <numbers>

#include "gs/sim/depth_camera.h"
#include "gs/sim/eval.h"
#include "gs/sim/frames.h"
#include "gs/sim/mesh_io.h"
#include "gs/sim/scenes.h"

namespace {

const gs::sim::TriangleMesh& plant() {
  static const gs::sim::TriangleMesh mesh = [] {
    const char* env = std::getenv("GS_SCENE_DIR");
    const std::filesystem::path dir = env != nullptr ? env : GS_BENCH_SCENE_DIR;
    if (auto m = gs::sim::loadMesh(dir / "powerplant_65m.ply")) {
      std::fprintf(stderr, "power plant: real mesh %s\n", (dir / "powerplant_65m.ply").c_str());
      return std::move(m).value();
    }
    std::fprintf(stderr, "power plant: built-in (no %s)\n", (dir / "powerplant_65m.ply").c_str());
    return gs::sim::builtinScene("powerplant").value();
  }();
  return mesh;
}

const gs::sim::RaycastScene& plantScene() {
  static const gs::sim::RaycastScene scene = gs::sim::RaycastScene::build(plant()).value();
  return scene;
}

// The building's south face from about 5 m at 6 m height: most pixels have a return.
gs::sim::UavPose viewPose(int i) {
  gs::sim::UavPose p;
  p.position = Eigen::Vector3d(-10.0 + 0.5 * (i % 20), -24.5, 6.0);
  p.yaw = (80.0 + 2.0 * (i % 10)) * std::numbers::pi / 180.0;
  return p;
}

void BM_DepthFrame(benchmark::State& state) {
  gs::sim::DepthCameraConfig cfg;
  cfg.threads = static_cast<int>(state.range(0));
  cfg.noise = cfg.smoothing = state.range(1) != 0;
  const gs::sim::DepthCamera cam(cfg);
  const auto& scene = plantScene();
  int i = 0;
  double valid = 0;
  for (auto _ : state) {
    auto img = cam.render(scene, gs::sim::T_W_C(viewPose(i)), static_cast<std::uint64_t>(i));
    benchmark::DoNotOptimize(img.depth.data());
    if (i == 0) {
      for (float d : img.depth) valid += d > 0;
      valid /= static_cast<double>(img.depth.size());
    }
    ++i;
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["valid_share"] = valid;
}
BENCHMARK(BM_DepthFrame)
    ->ArgNames({"threads", "noisy"})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_Eval(benchmark::State& state) {
  gs::sim::EvalConfig cfg;
  cfg.voxel = 0.3;
  cfg.min_range = 1.6;
  cfg.max_range = 8.0;
  cfg.threads = static_cast<int>(state.range(0));
  const auto box = plant().bounds();
  cfg.bounds = Eigen::AlignedBox3d(box.min().cast<double>() - Eigen::Vector3d(7, 7, 0),
                                   box.max().cast<double>() + Eigen::Vector3d(7, 7, 5));
  for (auto _ : state) {
    auto r = gs::sim::evaluate(plant(), plant(), cfg);
    if (!r) {
      state.SkipWithError(r.error().message().c_str());
      break;
    }
    state.counters["visibility_s"] = r->visibility_s;
    state.counters["visible_samples"] = static_cast<double>(r->visible_samples);
    state.counters["gt_samples"] = static_cast<double>(r->gt_samples);
  }
}
BENCHMARK(BM_Eval)
    ->ArgNames({"threads"})
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
