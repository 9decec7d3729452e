// Mapping benchmark (timed main, not a pass/fail test). Times what gsd runs: the map
// configuration comes from the scenario files through gs::server::mapperConfig (the function
// gsd itself calls: ray-cast integration with max_ray_length = camera range, clearing, hit
// evidence, the derived layers), the frames are 752×434 millimetre depth images rendered with
// the scenario's camera from a building-like scene. Every method, ours and the peers (OctoMap
// insertPointCloud, Open3D ScalableTSDFVolume::Integrate when built with it), integrates the
// same frames into a fresh map per pass; one warm-up pass of each, then --passes passes,
// interleaved so that all see the same machine load. Printed: medians over passes of ms per
// frame (wall; and the calling thread's CPU time on one thread), ratios of those medians, and
// one `BENCH {json}` line per method for scripts/bench.sh.
//
// Methods: "gsd" Mapper::integrate as gsd calls it (TSDF + hit evidence + ISEs + mesh +
// collision map); "tsdf" the TSDF integration alone with gsd's integrator config (the part the
// peers do); "scalar" the same with the scalar pixel kernel (checksum must equal "tsdf");
// "proj" projective integration (map.integration: projective), otherwise gsd's config.
// OctoMap clears along returns only (no-return pixels give it nothing), Open3D updates the
// truncation band only: both do less work per frame than "tsdf".
//
// Usage: bench_mapping [--frames 8] [--passes 5] [--threads 1,2] [--ours-only]
#include "analytic_scene.h"
#include "gs/mapping/mapper.h"
#include "gs/protocol/scenario.h"
#include "gs/server/map_config.h"

#include <octomap/OcTree.h>

#ifdef GS_HAVE_OPEN3D
#include <open3d/Open3D.h>
#endif
#ifdef GS_HAVE_OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <random>
#include <string>
#include <vector>

using namespace gs::mapping;
using Clock = std::chrono::steady_clock;

namespace {

testing::AnalyticScene buildingScene() {
  testing::AnalyticScene s;
  s.planes.push_back({Eigen::Vector3d(0, 0, 1), 0.0});                          // ground
  s.boxes.push_back({Eigen::Vector3d(-6, -4, 0), Eigen::Vector3d(6, 4, 9)});    // main hall
  s.boxes.push_back({Eigen::Vector3d(6, -2, 0), Eigen::Vector3d(9, 2, 5)});     // annex
  s.boxes.push_back({Eigen::Vector3d(-2, -5, 9), Eigen::Vector3d(2, 5, 11)});   // roof unit
  s.boxes.push_back({Eigen::Vector3d(-10, 6, 0), Eigen::Vector3d(-8, 8, 14)});  // chimney
  s.spheres.push_back({Eigen::Vector3d(3, 7, 2), 1.5});                         // tank
  return s;
}

// What a UAV sends: millimetre depth (0 = no return); depth_m holds the same values in metres
// for the peers, which take float depth, so that every method sees the same quantised image.
struct Frame {
  std::vector<std::uint16_t> mm;
  std::vector<float> m;
  DepthFrame frame;  // views mm
};

std::vector<Frame> renderFrames(const testing::AnalyticScene& scene,
                                const gs::protocol::Scenario& s, int n) {
  const auto& c = s.camera;
  const CameraIntrinsics k{c.fx, c.fy, s.cxOrCentre(), s.cyOrCentre(), c.min_range, c.max_range};
  std::vector<Frame> frames(static_cast<std::size_t>(n));
  // A ring around the hall at the distance the camera range allows, looking at it.
  const double stand_off = std::min(4.0, 0.6 * c.max_range);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    const Eigen::Vector3d eye((6 + stand_off) * std::cos(a), (4 + stand_off) * std::sin(a),
                              2.0 + (i % 3));
    const Eigen::Vector3d target(6 * std::cos(a), 4 * std::sin(a), 3.0);
    testing::RenderedFrame r;
    testing::render(scene, testing::lookAt(eye, target), k, c.width, c.height, &r);
    Frame& f = frames[static_cast<std::size_t>(i)];
    for (float d : r.depth_m) {
      const auto mm = static_cast<std::uint16_t>(d > 0 ? std::lround(d * 1000.0) : 0);
      f.mm.push_back(mm);
      f.m.push_back(static_cast<float>(mm * 1e-3));
    }
    f.frame = r.frame;
    f.frame.depth_m = {};
    f.frame.depth_mm = f.mm;
  }
  return frames;
}

double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// CPU time of the calling thread: on the shared machine other processes preempt us, and for
// one integration thread this is the cost without the waiting.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

// One pass: a fresh map, every frame integrated in order. Only the integration calls are timed
// (a peer's conversion of the image into its input is not).
struct Pass {
  double wall_ms = 0.0, cpu_ms = 0.0;  // per frame
  std::uint64_t checksum = 0;
};

// A method is a factory of passes: each call builds a fresh map and returns a per-frame step.
struct Method {
  std::string name;
  std::function<Pass(const std::vector<Frame>&)> run;
};

template <typename Step>
Pass timeFrames(const std::vector<Frame>& frames, Step&& step) {
  Pass p;
  for (const Frame& f : frames) {
    const auto a = Clock::now();
    const double c0 = threadCpuMs();
    step(f);
    p.cpu_ms += threadCpuMs() - c0;
    p.wall_ms += ms(a, Clock::now());
  }
  p.wall_ms /= static_cast<double>(frames.size());
  p.cpu_ms /= static_cast<double>(frames.size());
  return p;
}

Pass gsdPass(const std::vector<Frame>& frames, const Mapper::Config& mc) {
  Mapper mapper(mc);
  Pass p = timeFrames(frames, [&](const Frame& f) {
    const IntegrationResult r = mapper.integrate(f.frame);
    if (!r.ok()) std::fprintf(stderr, "integration refused: %s\n", r.status.message.c_str());
  });
  p.checksum = mapper.layer().checksum();
  return p;
}

Pass tsdfPass(const std::vector<Frame>& frames, const Mapper::Config& mc,
              const TsdfIntegrator::Config& ic) {
  TsdfLayer layer(mc.layer);
  TsdfIntegrator integrator(&layer, ic);
  Pass p = timeFrames(frames, [&](const Frame& f) { integrator.integrate(f.frame); });
  p.checksum = layer.checksum();
  return p;
}

void setPeerThreads(int threads) {
#ifdef GS_HAVE_OPENMP
  omp_set_num_threads(threads);
#else
  (void)threads;
#endif
}

#ifdef GS_HAVE_OPEN3D
Pass open3dPass(const std::vector<Frame>& frames, double voxel, double tau, int threads) {
  setPeerThreads(threads);
  using namespace open3d;
  pipelines::integration::ScalableTSDFVolume volume(
      voxel, tau, pipelines::integration::TSDFVolumeColorType::NoColor);
  const DepthFrame& f0 = frames.front().frame;
  const CameraIntrinsics& k = f0.intrinsics;
  const camera::PinholeCameraIntrinsic intr(f0.width, f0.height, k.fx, k.fy, k.cx, k.cy);
  std::vector<std::shared_ptr<geometry::RGBDImage>> images;
  for (const Frame& f : frames) {
    geometry::Image depth, color;
    depth.Prepare(f.frame.width, f.frame.height, 1, 4);
    color.Prepare(f.frame.width, f.frame.height, 3, 1);
    std::copy(f.m.begin(), f.m.end(), depth.PointerAs<float>());
    images.push_back(
        geometry::RGBDImage::CreateFromColorAndDepth(color, depth, 1.0, k.max_range, false));
  }
  std::size_t i = 0;
  return timeFrames(frames, [&](const Frame& f) {
    const Eigen::Matrix4d extrinsic = f.frame.T_W_C.inverse().matrix();  // camera <- world
    volume.Integrate(*images[i++], intr, extrinsic);
  });
}
#endif

Pass octomapPass(const std::vector<Frame>& frames, double voxel, int threads) {
  setPeerThreads(threads);
  octomap::OcTree tree(voxel);
  std::vector<octomap::Pointcloud> clouds;
  for (const Frame& f : frames) {
    octomap::Pointcloud cloud;
    const CameraIntrinsics& k = f.frame.intrinsics;
    const int w = f.frame.width;
    for (int v = 0; v < f.frame.height; ++v)
      for (int u = 0; u < w; ++u) {
        const double d = f.m[static_cast<std::size_t>(v) * w + u];
        if (!(d >= k.min_range)) continue;
        const Eigen::Vector3d p =
            f.frame.T_W_C * Eigen::Vector3d((u - k.cx) / k.fx * d, (v - k.cy) / k.fy * d, d);
        cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                        static_cast<float>(p.z()));
      }
    clouds.push_back(std::move(cloud));
  }
  std::size_t i = 0;
  return timeFrames(frames, [&](const Frame& f) {
    const Eigen::Vector3d o = f.frame.T_W_C.translation();
    tree.insertPointCloud(clouds[i++],
                          octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                           static_cast<float>(o.z())),
                          f.frame.intrinsics.max_range, false, true);
  });
}

gs::protocol::Scenario scenarioOrDie(const std::string& file) {
  auto s = gs::protocol::loadScenario(file);
  if (!s.ok()) {
    std::fprintf(stderr, "bench_mapping: %s: %s\n", file.c_str(), s.error().message().c_str());
    std::exit(2);
  }
  return s.value();
}

std::vector<int> parseList(const std::string& text) {
  std::vector<int> out;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    if (comma > at) out.push_back(std::max(1, std::atoi(text.substr(at, comma - at).c_str())));
    at = comma + 1;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int n_frames = 8, passes = 5;
  std::vector<int> thread_counts{1, 2};
  bool ours_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc)
      n_frames = std::max(1, std::atoi(argv[++i]));
    else if (a == "--passes" && i + 1 < argc)
      passes = std::max(1, std::atoi(argv[++i]));
    else if (a == "--threads" && i + 1 < argc)
      thread_counts = parseList(argv[++i]);
    else if (a == "--ours-only")
      ours_only = true;
    else {
      std::fprintf(stderr,
                   "usage: bench_mapping [--frames N] [--passes N] [--threads 1,2] "
                   "[--ours-only]\n");
      return 2;
    }
  }
  const testing::AnalyticScene scene = buildingScene();
  const char* kScenarios[] = {"S1_powerplant", "S2_liberty"};
  std::printf(
      "%d frames per pass, 1 warm-up + %d passes per method; ms/frame, medians over "
      "passes; ratios = peer / ours (> 1: we are faster)\n",
      n_frames, passes);
  std::printf("%-13s %-4s %-3s | %6s %6s %6s %6s %6s %6s | %8s %8s %8s %8s %8s | %s\n", "scenario",
              "vox", "thr", "gsd", "tsdf", "scalar", "proj", "octo", "open3d", "octo/tsd",
              "o3d/tsdf", "octo/prj", "o3d/prj", "scal/tsd", "thread CPU: tsdf proj octo o3d");
  for (const char* name : kScenarios) {
    const gs::protocol::Scenario s =
        scenarioOrDie(std::string(GS_SOURCE_DIR) + "/sim_clients/scenarios/" + name + ".yaml");
    const std::vector<Frame> frames = renderFrames(scene, s, n_frames);
    for (int threads : thread_counts) {
      const Mapper::Config mc = gs::server::mapperConfig(s, threads);
      TsdfIntegrator::Config scalar = mc.integrator, proj = mc.integrator;
      scalar.pixel_kernel = PixelKernel::kScalar;
      proj.projective = true;
      std::vector<Method> methods{
          {"gsd", [&](const auto& fs) { return gsdPass(fs, mc); }},
          {"tsdf", [&](const auto& fs) { return tsdfPass(fs, mc, mc.integrator); }},
          {"scalar", [&](const auto& fs) { return tsdfPass(fs, mc, scalar); }},
          {"proj", [&](const auto& fs) { return tsdfPass(fs, mc, proj); }},
      };
      if (!ours_only) {
        methods.push_back(
            {"octomap", [&](const auto& fs) { return octomapPass(fs, s.map.voxel, threads); }});
#ifdef GS_HAVE_OPEN3D
        const double tau = s.map.voxel * s.map.truncation_voxels;
        methods.push_back(
            {"open3d", [&](const auto& fs) { return open3dPass(fs, s.map.voxel, tau, threads); }});
#endif
      }
      for (const Method& m : methods) m.run(frames);  // warm-up
      std::vector<std::vector<double>> wall(methods.size()), cpu(methods.size());
      std::vector<std::uint64_t> sums(methods.size());
      for (int p = 0; p < passes; ++p)
        for (std::size_t i = 0; i < methods.size(); ++i) {
          const Pass r = methods[i].run(frames);
          wall[i].push_back(r.wall_ms);
          cpu[i].push_back(r.cpu_ms);
          sums[i] = r.checksum;
        }
      auto med = [&](const char* method, bool want_cpu) {
        for (std::size_t i = 0; i < methods.size(); ++i)
          if (methods[i].name == method) return median(want_cpu ? cpu[i] : wall[i]);
        return std::nan("");
      };
      auto ratio = [&](const char* peer, const char* ours) {
        return med(peer, false) / med(ours, false);
      };
      char cpu_text[80] = "";
      if (threads == 1)
        std::snprintf(cpu_text, sizeof(cpu_text), "%5.2f %5.2f %5.2f %5.2f", med("tsdf", true),
                      med("proj", true), med("octomap", true), med("open3d", true));
      std::printf(
          "%-13s %-4.2f %-3d | %6.2f %6.2f %6.2f %6.2f %6.2f %6.2f | %8.2f %8.2f %8.2f "
          "%8.2f %8.2f | %s%s\n",
          name, s.map.voxel, threads, med("gsd", false), med("tsdf", false), med("scalar", false),
          med("proj", false), med("octomap", false), med("open3d", false), ratio("octomap", "tsdf"),
          ratio("open3d", "tsdf"), ratio("octomap", "proj"), ratio("open3d", "proj"),
          ratio("scalar", "tsdf"), cpu_text,
          sums[1] == sums[2] ? "" : "  CHECKSUM MISMATCH tsdf vs scalar");
      for (std::size_t i = 0; i < methods.size(); ++i)
        std::printf(
            "BENCH {\"bench\":\"mapping_integrate\",\"scenario\":\"%s\",\"voxel\":%.2f,"
            "\"range_m\":%.1f,\"threads\":%d,\"method\":\"%s\",\"frames\":%d,"
            "\"passes\":%d,\"ms_per_frame\":%.4f,\"cpu_ms_per_frame\":%.4f}\n",
            name, s.map.voxel, s.camera.max_range, threads, methods[i].name.c_str(), n_frames,
            passes, median(wall[i]), median(cpu[i]));
      std::fflush(stdout);
    }
  }

  // Derived layers and queries in each scenario's configuration (1 integration thread), each
  // layer updated and timed on its own.
  for (const char* name : kScenarios) {
    const gs::protocol::Scenario s =
        scenarioOrDie(std::string(GS_SOURCE_DIR) + "/sim_clients/scenarios/" + name + ".yaml");
    const double voxel = s.map.voxel;
    const std::vector<Frame> frames = renderFrames(scene, s, n_frames);
    Mapper::Config mc = gs::server::mapperConfig(s, 1);
    mc.update_mesh = mc.update_ises = mc.update_collision = false;
    Mapper mapper(mc);
    MeshLayer mesh(&mapper.layer(), mc.mesh);
    IseTracker ises(&mapper.layer());
    CollisionMap collision(&mapper.layer(), mc.collision);
    std::vector<double> t_mesh_ise, t_ise, t_esdf;
    for (const auto& f : frames) {
      const IntegrationResult r = mapper.integrate(f.frame);
      const auto a = Clock::now();
      ises.update(r.changed_blocks);
      t_ise.push_back(ms(a, Clock::now()));
      mesh.update(r.changed_blocks);
      const auto b = Clock::now();
      collision.update(r.changed_blocks);
      t_esdf.push_back(ms(b, Clock::now()));
      t_mesh_ise.push_back(ms(a, b));
    }
    // Queries at random points of the scene's box: mostly never-observed space, which answers
    // "blocked" after one hash miss. The planner's roadmap queries free space, so the rate is
    // also measured at points whose sphere is free (every look-up hits a distance block).
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> ux(-12, 12), uz(0.5, 8);
    std::vector<Eigen::Vector3d> pts(200000), free_pts;
    for (auto& p : pts) p = Eigen::Vector3d(ux(rng), ux(rng), uz(rng));
    for (int tries = 0; free_pts.size() < 100000 && tries < 2000000; ++tries) {
      const Eigen::Vector3d p(ux(rng), ux(rng), uz(rng));
      if (collision.isSphereFree(p, 1.0)) free_pts.push_back(p);
    }
    auto rate = [&](const std::vector<Eigen::Vector3d>& q, std::size_t* n_free) {
      std::vector<double> mps;
      for (int rep = 0; rep < 5 && !q.empty(); ++rep) {
        std::size_t f = 0;
        const auto a = Clock::now();
        for (const auto& p : q) f += collision.isSphereFree(p, 1.0);
        mps.push_back(static_cast<double>(q.size()) / (ms(a, Clock::now()) * 1e3));
        *n_free = f;
      }
      return median(mps);
    };
    std::size_t free_mixed = 0, free_free = 0;
    const double rate_mixed = rate(pts, &free_mixed);
    const double rate_free = rate(free_pts, &free_free);
    const TsdfLayer& layer = mapper.layer();
    // Fingerprints of the derived layers: a speed-up must leave them unchanged.
    const Mesh m = mesh.extract();
    std::uint64_t h = 1469598103934665603ULL;
    auto mix = [&h](const void* data, std::size_t n) {
      for (std::size_t i = 0; i < n; ++i)
        h = (h ^ static_cast<const unsigned char*>(data)[i]) * 1099511628211ULL;
    };
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      mix(m.vertices[i].data(), sizeof(float) * 3);
      mix(m.normals[i].data(), sizeof(float) * 3);
    }
    for (const auto& t : m.triangles) mix(t.data(), sizeof(t));
    for (const auto& g : ises.ises()) mix(g.data(), sizeof(int) * 3);
    std::printf("voxel %.2f: ISE update %.2f ms/frame, mesh+ISE fingerprint %016llx\n", voxel,
                median(t_ise), static_cast<unsigned long long>(h));
    std::printf(
        "voxel %.2f: mesh+ISE update %.2f ms/frame (median), ESDF update %.2f ms/frame, "
        "sphere(r=1 m) queries %.2f M/s random (%.1f%% free), %.2f M/s in free space "
        "(%zu points), %zu blocks, %zu B/block TSDF (%.0f B/block incl. hash), %zu ISEs, "
        "%zu mesh triangles\n",
        voxel, median(t_mesh_ise), median(t_esdf), rate_mixed, 100.0 * free_mixed / pts.size(),
        rate_free, free_pts.size(), layer.numBlocks(), sizeof(TsdfBlock),
        static_cast<double>(layer.memoryBytes()) / std::max<std::size_t>(1, layer.numBlocks()),
        ises.size(), m.triangles.size());
    std::printf(
        "BENCH {\"bench\":\"mapping_derived\",\"scenario\":\"%s\",\"voxel\":%.2f,"
        "\"ise_ms\":%.4f,\"mesh_ise_ms\":%.4f,\"esdf_ms\":%.4f,"
        "\"sphere_queries_per_us_random\":%.4f,\"sphere_queries_per_us_free\":%.4f,"
        "\"free_points\":%zu,\"blocks\":%zu}\n",
        name, voxel, median(t_ise), median(t_mesh_ise), median(t_esdf), rate_mixed, rate_free,
        free_pts.size(), layer.numBlocks());
  }
  return 0;
}
