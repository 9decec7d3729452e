#include "gs/sim/eval.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <random>
#include <sstream>
#include <thread>

#include "eval_visibility.h"
#include "gs/sim/raycast_scene.h"
#include "threads.h"

namespace gs::sim {
namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

template <typename F>
void parallelFor(std::size_t n, int threads, F&& body) {
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    constexpr std::size_t kChunk = 1024;
    for (;;) {
      const std::size_t begin = next.fetch_add(kChunk);
      if (begin >= n) return;
      for (std::size_t i = begin; i < std::min(n, begin + kChunk); ++i) body(i);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
}

// Signed distance from p to the reconstruction along +-n (M3C2 with a vanishing cylinder):
// the nearer hit within `bound`; falls back to the closest point, signed by the normal.
float signedError(const RaycastScene& rec, const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                  float bound, const ClosestPoint& closest) {
  Ray ray;
  ray.origin = p;
  ray.t_far = bound;
  ray.direction = n;
  const RayHit front = rec.intersect(ray);
  ray.direction = -n;
  const RayHit back = rec.intersect(ray);
  // A hit along the normal much farther than the closest point is another surface (a corner,
  // the far wall), not this one: then the closest point decides.
  const float accept = 2.f * closest.distance + 1e-3f;
  if (front.hit() && front.t <= back.t && front.t <= accept) return front.t;
  if (back.hit() && back.t < front.t && back.t <= accept) return -back.t;
  // Past the edge of the reconstruction: the offset's component along the normal, so that an
  // edge in the sample's own plane counts as no error.
  return (closest.point - p).dot(n);
}

}  // namespace

EvalConfig evalConfigFor(const protocol::Scenario& s) {
  EvalConfig cfg;
  cfg.voxel = s.map.voxel;
  cfg.bounds = Eigen::AlignedBox3d(s.bounds.min, s.bounds.max);
  cfg.min_range = s.camera.min_range;
  cfg.max_range = s.camera.max_range;
  cfg.collision_radius = s.uav.collision_radius;
  cfg.max_elevation_deg = s.camera.fov_v_deg / 2.0;
  return cfg;
}

std::vector<SurfacePoint> sampleSurface(const TriangleMesh& mesh, double spacing,
                                        std::uint64_t seed) {
  std::vector<SurfacePoint> out;
  if (!(spacing > 0.0)) return out;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double per_m2 = 1.0 / (spacing * spacing);
  out.reserve(static_cast<std::size_t>(mesh.area() * per_m2 * 1.05) + 16);
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const double expected = mesh.triangleArea(f) * per_m2;
    // Stochastic rounding keeps the density right on meshes of many small triangles.
    std::size_t n = static_cast<std::size_t>(expected);
    if (uni(rng) < expected - static_cast<double>(n)) ++n;
    if (n == 0) continue;
    const auto& t = mesh.faces[f];
    const Eigen::Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    const Eigen::Vector3f normal = mesh.faceNormal(f);
    for (std::size_t s = 0; s < n; ++s) {
      const double r1 = std::sqrt(uni(rng)), r2 = uni(rng);
      const Eigen::Vector3f p = static_cast<float>(1 - r1) * a +
                                static_cast<float>(r1 * (1 - r2)) * b +
                                static_cast<float>(r1 * r2) * c;
      out.push_back({p, normal});
    }
  }
  return out;
}

protocol::Result<EvalReference> EvalReference::build(const TriangleMesh& gt,
                                                     const EvalConfig& cfg) {
  const auto t_start = Clock::now();
  if (!(cfg.voxel > 0.0)) return protocol::makeError("voxel", "must be > 0");
  if (!(cfg.min_range > 0.0 && cfg.max_range > cfg.min_range)) {
    return protocol::makeError("range", "need 0 < min < max");
  }
  if (!(cfg.collision_radius > 0.0)) return protocol::makeError("collision_radius", "must be > 0");
  if (gt.empty()) return protocol::makeError("gt", "ground-truth mesh has no triangles");
  auto gt_scene = RaycastScene::build(gt);
  if (!gt_scene) return gt_scene.error();

  EvalReference ref(std::move(gt_scene).value());
  ref.config_ = cfg;
  ref.threads_ = cfg.threads > 0
                     ? cfg.threads
                     : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  ref.spacing_ = cfg.sample_spacing > 0.0 ? cfg.sample_spacing : cfg.voxel / 3.0;
  if (cfg.bounds) {
    ref.bounds_ = cfg.bounds->cast<float>();
  } else {
    const Eigen::AlignedBox3f box = gt.bounds();
    const float grow = static_cast<float>(cfg.max_range);
    ref.bounds_ = Eigen::AlignedBox3f(box.min().array() - grow, box.max().array() + grow);
    ref.bounds_.min().z() = box.min().z();
  }

  const std::vector<SurfacePoint> points = sampleSurface(gt, ref.spacing_, cfg.seed);
  ref.gt_samples_ = points.size();
  detail::VisibilityParams vp;
  vp.bounds = ref.bounds_;
  vp.cell = static_cast<float>(cfg.grid_cell > 0.0 ? cfg.grid_cell
                                                   : std::min(0.25, cfg.collision_radius / 2.0));
  vp.collision_radius = static_cast<float>(cfg.collision_radius);
  vp.min_range = static_cast<float>(cfg.min_range);
  vp.max_range = static_cast<float>(cfg.max_range);
  vp.max_elevation_rad = static_cast<float>(cfg.max_elevation_deg * std::numbers::pi / 180.0);
  vp.directions = cfg.directions;
  vp.threads = ref.threads_;
  auto visible = detail::visibleSides(ref.gt_scene_, points, vp);
  if (!visible) return visible.error();
  ref.samples_ = std::move(visible).value();
  ref.visibility_s_ = seconds(t_start, Clock::now());
  return ref;
}

protocol::Result<EvalResult> EvalReference::evaluate(const TriangleMesh& rec) const {
  const auto t_start = Clock::now();
  EvalResult r;
  r.e_max = config_.voxel * std::sqrt(3.0) / 2.0;
  r.gt_samples = gt_samples_;
  r.visible_samples = samples_.size();
  r.visibility_s = visibility_s_;
  std::vector<EvalSample> samples = samples_;

  const float e_max = static_cast<float>(r.e_max);
  const float bound =
      static_cast<float>(config_.error_bound > 0.0 ? config_.error_bound : 2.0 * r.e_max);
  if (!rec.empty()) {
    auto rec_scene = RaycastScene::build(rec);
    if (!rec_scene) return rec_scene.error();
    parallelFor(samples.size(), threads_, [&](std::size_t i) {
      EvalSample& s = samples[i];
      const ClosestPoint c = rec_scene->closestPoint(s.position, e_max);
      if (!c.found()) return;
      s.covered = true;
      s.distance = c.distance;
      s.error = signedError(*rec_scene, s.position, s.normal, bound, c);
    });
    // Spurious surface: reconstruction samples farther than e_max from any ground truth.
    const std::vector<SurfacePoint> rec_points = sampleSurface(rec, spacing_, config_.seed + 1);
    std::vector<std::uint8_t> inside(rec_points.size()), spurious(rec_points.size());
    parallelFor(rec_points.size(), threads_, [&](std::size_t i) {
      inside[i] = bounds_.contains(rec_points[i].position);
      if (inside[i]) spurious[i] = !gt_scene_.closestPoint(rec_points[i].position, e_max).found();
    });
    for (std::size_t i = 0; i < rec_points.size(); ++i) {
      r.rec_samples += inside[i];
      r.spurious_samples += spurious[i];
    }
  }

  double sum = 0, sum2 = 0, sum_abs = 0;
  for (const auto& s : samples) {
    if (!s.covered) continue;
    ++r.covered_samples;
    sum += s.error;
    sum2 += static_cast<double>(s.error) * s.error;
    sum_abs += s.distance;
  }
  if (r.visible_samples > 0) r.coverage_pct = 100.0 * r.covered_samples / r.visible_samples;
  if (r.covered_samples > 0) {
    const double n = static_cast<double>(r.covered_samples);
    const double mean = sum / n;
    r.error_mean_cm = 100.0 * mean;
    r.error_std_cm = 100.0 * std::sqrt(std::max(0.0, sum2 / n - mean * mean));
    r.rmse_cm = 100.0 * std::sqrt(sum2 / n);
    r.c2m_mean_cm = 100.0 * sum_abs / n;
  }
  if (r.rec_samples > 0) r.spurious_pct = 100.0 * r.spurious_samples / r.rec_samples;
  if (config_.keep_samples) r.samples = std::move(samples);
  r.wall_time_s = visibility_s_ + seconds(t_start, Clock::now());
  return r;
}

protocol::Result<EvalResult> evaluate(const TriangleMesh& gt, const TriangleMesh& rec,
                                      const EvalConfig& cfg) {
  auto ref = EvalReference::build(gt, cfg);
  if (!ref) return ref.error();
  return ref->evaluate(rec);
}

std::string evalResultJson(const EvalResult& r) {
  nlohmann::json j;
  j["coverage_pct"] = r.coverage_pct;
  j["error_mean_cm"] = r.error_mean_cm;
  j["error_std_cm"] = r.error_std_cm;
  j["rmse_cm"] = r.rmse_cm;
  j["c2m_mean_cm"] = r.c2m_mean_cm;
  j["spurious_pct"] = r.spurious_pct;
  j["e_max_m"] = r.e_max;
  j["gt_samples"] = r.gt_samples;
  j["visible_samples"] = r.visible_samples;
  j["covered_samples"] = r.covered_samples;
  j["rec_samples"] = r.rec_samples;
  j["spurious_samples"] = r.spurious_samples;
  j["visibility_s"] = r.visibility_s;
  j["wall_time_s"] = r.wall_time_s;
  return j.dump(2);
}

std::string evalResultTable(const EvalResult& r) {
  std::ostringstream o;
  o << std::fixed;
  auto row = [&](const std::string& k, double v, int prec, const std::string& unit) {
    o << "  " << std::left << std::setw(26) << k << std::right << std::setw(12)
      << std::setprecision(prec) << v << " " << unit << "\n";
  };
  o << "gs-eval: reconstruction vs ground truth\n";
  row("coverage", r.coverage_pct, 2, "%");
  row("signed error mean", r.error_mean_cm, 3, "cm");
  row("signed error std", r.error_std_cm, 3, "cm");
  row("RMSE", r.rmse_cm, 3, "cm");
  row("cloud-to-mesh mean", r.c2m_mean_cm, 3, "cm");
  row("spurious surface", r.spurious_pct, 2, "%");
  row("e_max", r.e_max * 100.0, 2, "cm");
  row("GT samples", static_cast<double>(r.gt_samples), 0, "");
  row("visible samples", static_cast<double>(r.visible_samples), 0, "");
  row("covered samples", static_cast<double>(r.covered_samples), 0, "");
  row("reconstruction samples", static_cast<double>(r.rec_samples), 0, "");
  row("wall time", r.wall_time_s, 2, "s");
  return o.str();
}

}  // namespace gs::sim
