// Mapping benchmark (timed main, not a pass/fail test). Same synthetic 752×434 frames
// (fx = fy = 376) of a building-like scene for every method; prints ms/frame medians and
// ratios against Open3D ScalableTSDFVolume::Integrate and OctoMap insertPointCloud measured
// in the same run, then the incremental mesh + ISE + ESDF update time, the collision query rate
// and memory per block.
#include "analytic_scene.h"
#include "gs/mapping/mapper.h"

#include <octomap/OcTree.h>

#ifdef GS_HAVE_OPEN3D
#include <open3d/Open3D.h>
#endif
#ifdef GS_HAVE_OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <random>
#include <string>
#include <vector>

using namespace gs::mapping;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kW = 752, kH = 434;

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

std::vector<testing::RenderedFrame> renderFrames(const testing::AnalyticScene& scene, double range,
                                                 int n) {
  std::vector<testing::RenderedFrame> frames(static_cast<std::size_t>(n));
  const CameraIntrinsics k{376, 376, kW / 2.0, kH / 2.0, range < 6 ? 1.0 : 1.6, range};
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    const Eigen::Vector3d eye(10 * std::cos(a), 8 * std::sin(a), 2.0 + (i % 3));
    const Eigen::Vector3d target(6 * std::cos(a), 4 * std::sin(a), 3.0);
    testing::render(scene, testing::lookAt(eye, target), k, kW, kH,
                    &frames[static_cast<std::size_t>(i)]);
    frames[static_cast<std::size_t>(i)].frame.depth_m = frames[static_cast<std::size_t>(i)].depth_m;
  }
  return frames;
}

double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// CPU time of the calling thread: on the shared machine other processes preempt us, and for
// one integration thread this is the cost without the waiting.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

// Medians per frame: wall time, and the calling thread's CPU time (the cost without waiting
// for a core; with one thread on a shared machine the robust figure).
struct Timing {
  double wall = 0.0, cpu = 0.0;
};

struct Run {
  Timing t;
  std::size_t blocks = 0;
  std::uint64_t checksum = 0;
};

Run benchOurs(const std::vector<testing::RenderedFrame>& frames, double voxel, int threads,
              bool clearing, bool projective) {
  TsdfLayer::Config lc;
  lc.voxel_size = voxel;
  TsdfLayer layer(lc);
  TsdfIntegrator::Config ic;
  ic.num_threads = threads;
  ic.clearing = clearing;
  ic.projective = projective;
  TsdfIntegrator integrator(&layer, ic);
  std::vector<double> t, cpu;
  for (const auto& f : frames) {
    const auto a = Clock::now();
    const double c0 = threadCpuMs();
    const IntegrationResult r = integrator.integrate(f.frame);
    cpu.push_back(threadCpuMs() - c0);
    t.push_back(ms(a, Clock::now()));
    if (!r.ok()) std::fprintf(stderr, "integration refused: %s\n", r.status.message.c_str());
  }
  return {{median(t), median(cpu)}, layer.numBlocks(), layer.checksum()};
}

#ifdef GS_HAVE_OPEN3D
Timing benchOpen3d(const std::vector<testing::RenderedFrame>& frames, double voxel, double range,
                   int threads) {
#ifdef GS_HAVE_OPENMP
  omp_set_num_threads(threads);
#else
  (void)threads;
#endif
  using namespace open3d;
  pipelines::integration::ScalableTSDFVolume volume(
      voxel, 4 * voxel, pipelines::integration::TSDFVolumeColorType::NoColor);
  const camera::PinholeCameraIntrinsic intr(kW, kH, 376, 376, kW / 2.0, kH / 2.0);
  std::vector<double> t, cpu;
  for (const auto& f : frames) {
    geometry::Image depth, color;
    depth.Prepare(kW, kH, 1, 4);
    color.Prepare(kW, kH, 3, 1);
    std::copy(f.depth_m.begin(), f.depth_m.end(), depth.PointerAs<float>());
    auto rgbd = geometry::RGBDImage::CreateFromColorAndDepth(color, depth, 1.0, range, false);
    const Eigen::Matrix4d extrinsic = f.frame.T_W_C.inverse().matrix();  // camera <- world
    const auto a = Clock::now();
    const double c0 = threadCpuMs();
    volume.Integrate(*rgbd, intr, extrinsic);
    cpu.push_back(threadCpuMs() - c0);
    t.push_back(ms(a, Clock::now()));
  }
  return {median(t), median(cpu)};
}
#endif

Timing benchOctomap(const std::vector<testing::RenderedFrame>& frames, double voxel, double range,
                    int threads, int max_frames) {
#ifdef GS_HAVE_OPENMP
  omp_set_num_threads(threads);
#else
  (void)threads;
#endif
  octomap::OcTree tree(voxel);
  std::vector<double> t, cpu;
  for (int i = 0; i < max_frames && i < static_cast<int>(frames.size()); ++i) {
    const auto& f = frames[static_cast<std::size_t>(i)];
    octomap::Pointcloud cloud;
    const CameraIntrinsics& k = f.frame.intrinsics;
    for (int v = 0; v < kH; ++v)
      for (int u = 0; u < kW; ++u) {
        const double d = f.depth_m[static_cast<std::size_t>(v) * kW + u];
        if (!(d > 0)) continue;
        const Eigen::Vector3d p =
            f.frame.T_W_C * Eigen::Vector3d((u - k.cx) / k.fx * d, (v - k.cy) / k.fy * d, d);
        cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                        static_cast<float>(p.z()));
      }
    const Eigen::Vector3d o = f.frame.T_W_C.translation();
    const auto a = Clock::now();
    const double c0 = threadCpuMs();
    tree.insertPointCloud(cloud,
                          octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                           static_cast<float>(o.z())),
                          range, false, true);
    cpu.push_back(threadCpuMs() - c0);
    t.push_back(ms(a, Clock::now()));
  }
  return {median(t), median(cpu)};
}

}  // namespace

// Usage: bench_mapping [frames=8] [octomap_frames=2] [--ours-only]. --ours-only skips the
// peers (for profiling). "ray" is the default integration (free space carved along the rays),
// "proj" the projective carving option, "ray nc" ray carving with clearing off (only the
// returns, the work OctoMap is given). The layer checksums show that a speed-up left a map
// bit-identical. Ratios > 1 mean we are faster.
int main(int argc, char** argv) {
  const int n_frames = argc > 1 ? std::atoi(argv[1]) : 8;
  const int octo_frames = argc > 2 ? std::atoi(argv[2]) : 2;
  const bool ours_only = argc > 3 && std::string(argv[3]) == "--ours-only";
  const testing::AnalyticScene scene = buildingScene();
  std::printf("frames %dx%d fx=fy=376, %d frames per config (OctoMap: %d); ms/frame medians\n", kW,
              kH, n_frames, octo_frames);
  std::printf("%-5s %-4s %-3s | %6s %6s %6s %6s %6s | %7s %7s %8s %8s | %-28s | %s\n", "voxel",
              "range", "thr", "ray", "proj", "ray nc", "open3d", "octo", "o3d/ray", "o3d/prj",
              "octo/ray", "octo/prj", "thread CPU: ray proj o3d octo",
              "blocks, checksums ray proj");
  for (double voxel : {0.15, 0.3})
    for (double range : {5.0, 8.0}) {
      const auto frames = renderFrames(scene, range, n_frames);
      for (int threads : {1, 2}) {
        const Run ray = benchOurs(frames, voxel, threads, true, false);
        const Run ray_nc = benchOurs(frames, voxel, threads, false, false);
        const Run proj = benchOurs(frames, voxel, threads, true, true);
        Timing o3d, octo;
#ifdef GS_HAVE_OPEN3D
        if (!ours_only) o3d = benchOpen3d(frames, voxel, range, threads);
#endif
        if (!ours_only) octo = benchOctomap(frames, voxel, range, threads, octo_frames);
        char cpu[64] = "";
        if (threads == 1)
          std::snprintf(cpu, sizeof(cpu), "%5.2f %5.2f %5.2f %5.2f", ray.t.cpu, proj.t.cpu, o3d.cpu,
                        octo.cpu);
        std::printf(
            "%-5.2f %-4.1f %-3d | %6.2f %6.2f %6.2f %6.2f %6.2f | %7.2f %7.2f %8.2f %8.2f | %-28s "
            "| "
            "%zu %016llx %016llx\n",
            voxel, range, threads, ray.t.wall, proj.t.wall, ray_nc.t.wall, o3d.wall, octo.wall,
            o3d.wall / ray.t.wall, o3d.wall / proj.t.wall, octo.wall / ray.t.wall,
            octo.wall / proj.t.wall, cpu, ray.blocks, static_cast<unsigned long long>(ray.checksum),
            static_cast<unsigned long long>(proj.checksum));
        std::fflush(stdout);
      }
    }

  // Derived layers and queries at the paper's two resolutions (8 m range, 1 integration thread).
  for (double voxel : {0.15, 0.3}) {
    const auto frames = renderFrames(scene, 8.0, n_frames);
    Mapper::Config mc;
    mc.layer.voxel_size = voxel;
    mc.update_mesh = mc.update_ises = mc.update_collision = false;
    Mapper mapper(mc);
    MeshLayer mesh(&mapper.layer());
    IseTracker ises(&mapper.layer());
    CollisionMap collision(&mapper.layer());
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
  }
  return 0;
}
