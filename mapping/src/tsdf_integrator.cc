#include "gs/mapping/tsdf_integrator.h"

#include "gs/mapping/ray_cast.h"
#include "integrator_pixels.h"
#include "parallel.h"
#include "projective_integration.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace gs::mapping {
namespace {

using detail::Accum;
using detail::FlatMap;
using detail::kClearingBit;
using detail::kFalloffScale;  // rays this many half-diagonals off a voxel centre skip it
using detail::kFixedScale;
using detail::packKey;
using detail::traverseVoxels;
using detail::unpackKey;
#ifdef GS_INTEGRATOR_SSE2
using detail::simdRow;
#endif
#ifdef GS_INTEGRATOR_AVX512
using detail::simdRow512;
#endif

// floor() and llround() are library calls without SSE4.1; these compile to a conversion.
inline int fastFloor(double x) {
  const int i = static_cast<int>(x);
  return x < i ? i - 1 : i;
}

struct Ray {
  Eigen::Vector3d end_W;
  float count = 1.0f;
  bool clearing = false;
};

struct PixelEnd {
  Eigen::Vector3d p_W;
  bool clearing;
};

// A ray's direction and the parameter range [t0, t1] (metres from the sensor) it updates.
struct Segment {
  Eigen::Vector3d dir;
  double t0 = 0.0, t1 = 0.0, len = 0.0;
  bool valid = false;
};

}  // namespace

// Buffers kept between frames (see ProjectiveImage).
struct TsdfIntegrator::Scratch {
  detail::ProjectiveImage image;
  std::vector<float> weights, distances;
};

TsdfIntegrator::TsdfIntegrator(TsdfLayer* layer, const Config& config)
    : layer_(layer), config_(config), scratch_(std::make_unique<Scratch>()) {
  if (config_.num_threads < 1) config_.num_threads = 1;
}

TsdfIntegrator::~TsdfIntegrator() = default;
TsdfIntegrator::TsdfIntegrator(TsdfIntegrator&&) noexcept = default;
TsdfIntegrator& TsdfIntegrator::operator=(TsdfIntegrator&&) noexcept = default;

void TsdfIntegrator::integrateProjective(const DepthFrame& f, IntegrationResult* result) {
  const double v = layer_->voxelSize();
  const double tau = layer_->truncation();
  const float max_weight = layer_->config().max_weight;
  const int threads = config_.num_threads;
  detail::ProjectiveParams params;
  params.tau = tau;
  params.max_z = f.intrinsics.max_range;
  params.clearing = config_.clearing;
  params.carving = config_.carving;
  params.max_ray_length = config_.max_ray_length;
  params.threads = threads;
  params.kernel = detail::projectiveKernel(config_.pixel_kernel);
  result->stats.pixel_kernel = params.kernel;
  const double grain_in = config_.projective_thread_grain;  // NaN or absurd: the default
  params.thread_grain = grain_in >= 0.0 && grain_in <= 1e3 ? grain_in : 1.0;
  detail::ProjectiveImage& image = scratch_->image;
  detail::scanPixels(f, params, &image);
  result->stats.surface_pixels = image.surface_pixels;
  result->stats.clearing_pixels = image.clearing_pixels;

  // Updates per candidate block (independent, so any schedule gives the same numbers), then
  // the blocks that got any, allocated in index order and written one block per thread.
  const std::vector<BlockIndex> candidates = detail::frustumBlocks(f, image, layer_->blockSize());
  const std::size_t cells = candidates.size() * kVoxelsPerBlock;
  if (scratch_->weights.size() < cells) {
    scratch_->weights.resize(cells);
    scratch_->distances.resize(cells);
  }
  // ~0.85 µs per candidate block and ~0.5 µs per updated block on one core: threads only for
  // frames with a few hundred blocks per thread (see threadsFor).
  const double grain = params.thread_grain;
  const int update_threads =
      threadsFor(candidates.size(), static_cast<std::size_t>(300 * grain), threads);
  std::vector<std::uint8_t> updated(candidates.size(), 0);
  std::atomic<std::size_t> next{0};
  parallelFor(
      static_cast<std::size_t>(update_threads), update_threads, [&](int, std::size_t, std::size_t) {
        for (std::size_t i; (i = next.fetch_add(1, std::memory_order_relaxed)) < candidates.size();)
          updated[i] = detail::blockUpdates(candidates[i], f, params, v,
                                            &scratch_->weights[i * kVoxelsPerBlock],
                                            &scratch_->distances[i * kVoxelsPerBlock]);
      });
  std::vector<std::pair<std::size_t, TsdfBlock*>> work;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (!updated[i]) continue;
    work.emplace_back(i, &layer_->allocateBlock(candidates[i]));
    result->changed_blocks.push_back(candidates[i]);
  }
  parallelFor(work.size(), threadsFor(work.size(), static_cast<std::size_t>(500 * grain), threads),
              [&](int, std::size_t begin, std::size_t end) {
                for (std::size_t j = begin; j < end; ++j) {
                  const float* w = &scratch_->weights[work[j].first * kVoxelsPerBlock];
                  const float* d = &scratch_->distances[work[j].first * kVoxelsPerBlock];
                  for (int i = 0; i < kVoxelsPerBlock; ++i) {
                    if (!(w[i] > 0.0f)) continue;
                    TsdfVoxel& vox = work[j].second->voxels[i];
                    const float new_w = vox.weight + w[i];
                    vox.distance = (vox.distance * vox.weight + d[i] * w[i]) / new_w;
                    vox.weight = std::min(new_w, max_weight);
                  }
                }
              });
  result->stats.blocks_touched = work.size();
}

IntegrationResult TsdfIntegrator::integrate(const DepthFrame& f) {
  const auto t_start = std::chrono::steady_clock::now();
  IntegrationResult result;
  result.status = validate(f, config_);
  if (!result.ok()) return result;

  const double v = layer_->voxelSize();
  const double inv_v = 1.0 / v;
  const double tau = layer_->truncation();
  const double block_size = layer_->blockSize();
  const float max_weight = layer_->config().max_weight;
  const CameraIntrinsics& k = f.intrinsics;
  double max_z = k.max_range;
  const Eigen::Matrix3d R = f.T_W_C.linear();
  const Eigen::Vector3d o_W = f.T_W_C.translation();
  if (config_.projective) {
    integrateProjective(f, &result);
    result.stats.milliseconds =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start)
            .count();
    return result;
  }
  const int threads = config_.num_threads;
  const bool bundle = config_.bundle_rays;

  // --- 1. Pixels to (bundled) rays. Rows are split over threads. ---------------------------
  const bool clearing_on = config_.clearing;
  const PixelKernel kernel = bundle
                                 ? detail::pickKernel(config_.pixel_kernel, o_W, k.max_range, inv_v)
                                 : PixelKernel::kAuto;
  result.stats.pixel_kernel = kernel;
#ifdef GS_INTEGRATOR_SSE2
  const bool simd = kernel == PixelKernel::kSse2 || kernel == PixelKernel::kAvx512;
#endif
  const double max_ray_length = config_.max_ray_length;
  // Same expression per column as before, computed once per frame instead of per pixel.
  // Padded to whole 8-pixel groups for the vector kernels.
  std::vector<double> x_of_u(static_cast<std::size_t>(f.width) + 8, 0.0);
  for (int u = 0; u < f.width; ++u) {
    x_of_u[static_cast<std::size_t>(u)] = (static_cast<double>(u) - k.cx) / k.fx;
  }
  struct Local {
    FlatMap<Accum> bundles;
    std::vector<Ray> rays;  // unbundled mode, in pixel order
    std::size_t surface = 0, clearing = 0;
  };
  std::vector<Local> locals(static_cast<std::size_t>(threads));
  parallelFor(static_cast<std::size_t>(f.height), threads,
              [&](int t, std::size_t row_begin, std::size_t row_end) {
                Local& L = locals[static_cast<std::size_t>(t)];
                std::uint64_t run_key = 0;
                Accum run;
                auto flush = [&] {
                  if (run.count == 0) return;
                  Accum& a = L.bundles[run_key];
                  for (int i = 0; i < 3; ++i) a.sum[i] += run.sum[i];
                  a.count += run.count;
                  run = Accum();
                };
                auto flush_run = [&](std::uint64_t key, const Accum& done) {
                  Accum& a = L.bundles[key];
                  for (int i = 0; i < 3; ++i) a.sum[i] += done.sum[i];
                  a.count += done.count;
                };
                std::vector<double> row_d(static_cast<std::size_t>(f.width) + 8, 1.0);
                std::vector<double> row_scale(static_cast<std::size_t>(f.width) + 8, 1.0);
                std::vector<std::uint8_t> row_kind(static_cast<std::size_t>(f.width) + 8, 0);
                // Counters and input pointers in locals: through L and f (which the byte stores may
                // alias) every pixel paid a load-add-store chain.
                std::size_t n_surface = 0, n_clearing = 0;
                const float* depth_m = f.depth_m.empty() ? nullptr : f.depth_m.data();
                const std::uint16_t* depth_mm = f.depth_mm.empty() ? nullptr : f.depth_mm.data();
                const double min_range = k.min_range;
                const int width = f.width;
                for (std::size_t row = row_begin; row < row_end; ++row) {
                  const double y = (static_cast<double>(row) - k.cy) / k.fy;
#ifdef GS_INTEGRATOR_SSE2
                  if (simd) {
                    const detail::RowClass rc{min_range, max_z, max_ray_length, clearing_on};
                    const std::size_t offset = row * static_cast<std::size_t>(width);
                    if (depth_mm != nullptr) {
                      detail::classifyRow(depth_mm + offset, 1e-3, x_of_u.data(), width, y, rc,
                                          row_d.data(), row_kind.data(), row_scale.data(),
                                          &n_surface, &n_clearing);
                    } else {
                      detail::classifyRow(depth_m + offset, 1.0, x_of_u.data(), width, y, rc,
                                          row_d.data(), row_kind.data(), row_scale.data(),
                                          &n_surface, &n_clearing);
                    }
#ifdef GS_INTEGRATOR_AVX512
                    if (kernel == PixelKernel::kAvx512) {
                      simdRow512(row_d.data(), row_scale.data(), row_kind.data(), x_of_u.data(),
                                 f.width, y, R, o_W, inv_v, &run_key, &run, flush_run);
                      continue;
                    }
#endif
                    simdRow(row_d.data(), row_scale.data(), row_kind.data(), x_of_u.data(), f.width,
                            y, R, o_W, inv_v, &run_key, &run, flush_run);
                    continue;
                  }
#endif
                  for (int u = 0; u < f.width; ++u) {
                    const std::size_t i =
                        row * static_cast<std::size_t>(f.width) + static_cast<std::size_t>(u);
                    double d = f.depth_mm.empty() ? static_cast<double>(f.depth_m[i])
                                                  : f.depth_mm[i] * 1e-3;
                    bool clearing = false;
                    if (!(d > 0.0) || d > max_z) {  // no return (0 / NaN) or beyond range
                      if (!clearing_on) continue;
                      d = max_z;
                      clearing = true;
                    } else if (d < k.min_range) {
                      continue;
                    }
                    const double x = x_of_u[static_cast<std::size_t>(u)];
                    Eigen::Vector3d p_C(x * d, y * d, d);
                    if (max_ray_length > 0.0) {
                      const double len = p_C.norm();
                      if (len > max_ray_length) {
                        if (!clearing_on) continue;
                        p_C *= max_ray_length / len;
                        clearing = true;
                      }
                    }
                    const Eigen::Vector3d p_W = R * p_C + o_W;
                    if (clearing) {
                      ++n_clearing;
                    } else {
                      ++n_surface;
                    }
                    if (!bundle) {
                      L.rays.push_back({p_W, 1.0f, clearing});
                      continue;
                    }
                    const Index3 vi(fastFloor(p_W.x() * inv_v), fastFloor(p_W.y() * inv_v),
                                    fastFloor(p_W.z() * inv_v));
                    const std::uint64_t key = packKey(vi) | (clearing ? kClearingBit : 0);
                    if (key != run_key) {
                      flush();
                      run_key = key;
                    }
                    for (int a = 0; a < 3; ++a)
                      run.sum[a] += static_cast<std::int64_t>(p_W[a] * kFixedScale);
                    ++run.count;
                  }
                }
                flush();
                L.surface += n_surface;
                L.clearing += n_clearing;
              });

  std::vector<Ray> rays;
  for (const Local& L : locals) {
    result.stats.surface_pixels += L.surface;
    result.stats.clearing_pixels += L.clearing;
  }
  if (bundle) {
    FlatMap<Accum>& merged = locals[0].bundles;
    for (std::size_t t = 1; t < locals.size(); ++t) {
      locals[t].bundles.forEach([&](std::uint64_t key, const Accum& a) {
        Accum& m = merged[key];
        for (int i = 0; i < 3; ++i) m.sum[i] += a.sum[i];
        m.count += a.count;
      });
    }
    std::vector<std::pair<std::uint64_t, Accum>> sorted;
    sorted.reserve(merged.size());
    merged.forEach([&](std::uint64_t key, const Accum& a) { sorted.emplace_back(key, a); });
    std::sort(sorted.begin(), sorted.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    rays.reserve(sorted.size());
    for (const auto& [key, a] : sorted) {
      Eigen::Vector3d mean;
      for (int i = 0; i < 3; ++i) {
        mean[i] = static_cast<double>(a.sum[i]) / (kFixedScale * static_cast<double>(a.count));
      }
      rays.push_back({mean, static_cast<float>(a.count), (key & kClearingBit) != 0});
    }
  } else {
    for (Local& L : locals) rays.insert(rays.end(), L.rays.begin(), L.rays.end());
  }
  result.stats.rays = rays.size();

  // Segment of ray r (parameter t in metres from the sensor) that updates voxels.
  auto segment = [&](const Ray& r, Eigen::Vector3d* dir, double* t0, double* t1) {
    const Eigen::Vector3d d = r.end_W - o_W;
    const double len = d.norm();
    if (!(len > 1e-9)) return false;
    *dir = d / len;
    if (r.clearing) {
      *t0 = 0.0;
      *t1 = len;
    } else {
      *t0 = config_.carving ? 0.0 : std::max(0.0, len - tau);
      *t1 = len + tau;
    }
    return true;
  };

  // --- 2. Which rays cross which block (block-level DDA), ray ids ascending per block. ---
  std::vector<Segment> segments(rays.size());
  std::vector<FlatMap<std::vector<std::uint32_t>>> block_rays(static_cast<std::size_t>(threads));
  parallelFor(rays.size(), threads, [&](int t, std::size_t begin, std::size_t end) {
    auto& map = block_rays[static_cast<std::size_t>(t)];
    for (std::size_t i = begin; i < end; ++i) {
      Segment& sg = segments[i];
      sg.valid = segment(rays[i], &sg.dir, &sg.t0, &sg.t1);
      if (!sg.valid) continue;
      sg.len = (rays[i].end_W - o_W).norm();
      const Eigen::Vector3d dir = sg.dir;
      const double t0 = sg.t0, t1 = sg.t1;
      traverseGrid(o_W + dir * t0, o_W + dir * t1, block_size,
                   [&](const Index3& b, double, double) {
                     map[packKey(b)].push_back(static_cast<std::uint32_t>(i));
                     return true;
                   });
    }
  });
  auto& all = block_rays[0];
  for (std::size_t t = 1; t < block_rays.size(); ++t) {
    block_rays[t].forEach([&](std::uint64_t key, std::vector<std::uint32_t>& ids) {
      auto& dst = all[key];
      dst.insert(dst.end(), ids.begin(), ids.end());
    });
  }
  struct Work {
    BlockIndex index;
    TsdfBlock* block;
    const std::vector<std::uint32_t>* rays;
  };
  std::vector<Work> work;
  work.reserve(all.size());
  all.forEach([&](std::uint64_t key, const std::vector<std::uint32_t>& ids) {
    work.push_back({unpackKey(key), nullptr, &ids});
  });
  std::sort(work.begin(), work.end(),
            [](const Work& a, const Work& b) { return Index3Less()(a.index, b.index); });
  for (Work& w : work) w.block = &layer_->allocateBlock(w.index);

  // --- 3. Per-block voxel updates: one thread owns a block, rays applied in id order. ------
  const double min_z = v;
  const double inv_half_diagonal = 1.0 / (0.5 * std::sqrt(3.0) * v * kFalloffScale);
  // Blocks are handed out one at a time, most rays first: near blocks carry many more rays
  // than far ones, so contiguous chunks left one thread idle. Blocks are independent, so the
  // schedule cannot change the result.
  std::vector<std::uint32_t> order(work.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::uint32_t>(i);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return work[a].rays->size() != work[b].rays->size()
               ? work[a].rays->size() > work[b].rays->size()
               : a < b;
  });
  std::atomic<std::size_t> next_work{0};
  parallelFor(static_cast<std::size_t>(threads), threads, [&](int, std::size_t, std::size_t) {
    for (std::size_t oi; (oi = next_work.fetch_add(1, std::memory_order_relaxed)) < order.size();) {
      const Work& w = work[order[oi]];
      const Eigen::Vector3i base = w.index * kBlockSide;
      const Eigen::Vector3d lo = base.cast<double>() * v;
      const Eigen::Vector3d hi = lo + Eigen::Vector3d::Constant(block_size);
      for (const std::uint32_t ri : *w.rays) {
        const Ray& r = rays[ri];
        const Segment& sg = segments[ri];
        if (!sg.valid) continue;
        const Eigen::Vector3d& dir = sg.dir;
        double s0 = sg.t0, s1 = sg.t1;
        // Clip the segment to the block (slab test).
        for (int a = 0; a < 3; ++a) {
          if (dir[a] != 0.0) {
            double ta = (lo[a] - o_W[a]) / dir[a];
            double tb = (hi[a] - o_W[a]) / dir[a];
            if (ta > tb) std::swap(ta, tb);
            s0 = std::max(s0, ta);
            s1 = std::min(s1, tb);
          } else if (o_W[a] < lo[a] || o_W[a] > hi[a]) {
            s1 = -1.0;
          }
        }
        if (!(s1 > s0)) continue;
        const double len = sg.len;
        // Two passes: the traversal (branchy, cheap) lists the block's voxels on the segment,
        // then the updates (divisions and square roots) run as a straight loop whose
        // iterations overlap instead of being cut by the traversal's mispredicted steps.
        // A segment clipped to one block crosses at most 3·8 voxels; the buffer flushes
        // when full anyway.
        constexpr int kMaxVisits = 64;
        Index3 visits[kMaxVisits];
        int n = 0;
        auto apply = [&] {
          // Weight increments first (two voxels per instruction where SSE2 is there; the
          // lanes do the scalar expressions' operations in the same order), then the updates.
          alignas(16) float w_incs[kMaxVisits + 1], sdfs[kMaxVisits + 1];
          bool keep[kMaxVisits + 1];
          int i = 0;
#ifdef GS_INTEGRATOR_SSE2
          {
            const __m128d half = _mm_set1_pd(0.5), vv = _mm_set1_pd(v);
            const __m128d ox = _mm_set1_pd(o_W.x()), oy = _mm_set1_pd(o_W.y()),
                          oz = _mm_set1_pd(o_W.z());
            const __m128d dx = _mm_set1_pd(dir.x()), dy = _mm_set1_pd(dir.y()),
                          dz = _mm_set1_pd(dir.z());
            const __m128d vlen = _mm_set1_pd(len), vtau = _mm_set1_pd(tau),
                          vntau = _mm_set1_pd(-tau), vminz = _mm_set1_pd(min_z),
                          zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0),
                          vihd = _mm_set1_pd(inv_half_diagonal),
                          vcount = _mm_set1_pd(static_cast<double>(r.count));
            for (; i + 1 < n; i += 2) {
              const Index3& g0 = visits[i];
              const Index3& g1 = visits[i + 1];
              const __m128d ocx =
                  _mm_sub_pd(_mm_mul_pd(_mm_add_pd(_mm_set_pd(g1.x(), g0.x()), half), vv), ox);
              const __m128d ocy =
                  _mm_sub_pd(_mm_mul_pd(_mm_add_pd(_mm_set_pd(g1.y(), g0.y()), half), vv), oy);
              const __m128d ocz =
                  _mm_sub_pd(_mm_mul_pd(_mm_add_pd(_mm_set_pd(g1.z(), g0.z()), half), vv), oz);
              const __m128d along = _mm_add_pd(_mm_add_pd(_mm_mul_pd(ocx, dx), _mm_mul_pd(ocy, dy)),
                                               _mm_mul_pd(ocz, dz));
              const __m128d sdf_raw = r.clearing ? vtau : _mm_sub_pd(vlen, along);
              const __m128d sdf = _mm_min_pd(vtau, sdf_raw);  // std::min(sdf, tau)
              const __m128d sq = _mm_add_pd(_mm_add_pd(_mm_mul_pd(ocx, ocx), _mm_mul_pd(ocy, ocy)),
                                            _mm_mul_pd(ocz, ocz));
              const __m128d z = _mm_max_pd(vminz, _mm_sqrt_pd(sq));  // std::max(norm, min_z)
              const __m128d perp =
                  _mm_sqrt_pd(_mm_max_pd(_mm_sub_pd(sq, _mm_mul_pd(along, along)), zero));
              const __m128d falloff = _mm_sub_pd(one, _mm_mul_pd(perp, vihd));
              const __m128d w_inc = _mm_div_pd(_mm_mul_pd(falloff, vcount), _mm_mul_pd(z, z));
              const int ok = _mm_movemask_pd(
                  _mm_andnot_pd(_mm_cmplt_pd(sdf_raw, vntau), _mm_cmpgt_pd(falloff, zero)));
              alignas(16) float wf[4], sf[4];
              _mm_store_ps(wf, _mm_cvtpd_ps(w_inc));
              _mm_store_ps(sf, _mm_cvtpd_ps(sdf));
              w_incs[i] = wf[0];
              w_incs[i + 1] = wf[1];
              sdfs[i] = sf[0];
              sdfs[i + 1] = sf[1];
              keep[i] = (ok & 1) != 0;
              keep[i + 1] = (ok & 2) != 0;
            }
          }
#endif
          for (; i < n; ++i) {
            const Index3& g = visits[i];
            const Eigen::Vector3d c = (g.cast<double>().array() + 0.5).matrix() * v;
            const Eigen::Vector3d oc = c - o_W;
            double sdf = r.clearing ? tau : len - oc.dot(dir);
            keep[i] = false;
            if (sdf < -tau) continue;
            sdf = std::min(sdf, tau);
            const double z = std::max(oc.norm(), min_z);
            // A ray clipping a voxel's corner says little about the voxel's centre; without
            // this falloff grazing rays at silhouettes pull surface voxels positive (erosion).
            const double along = oc.dot(dir);
            const double perp = std::sqrt(std::max(0.0, oc.squaredNorm() - along * along));
            const double falloff = 1.0 - perp * inv_half_diagonal;
            if (falloff <= 0.0) continue;
            w_incs[i] = static_cast<float>(falloff * r.count / (z * z));
            sdfs[i] = static_cast<float>(sdf);
            keep[i] = true;
          }
          for (int j = 0; j < n; ++j) {
            if (!keep[j]) continue;
            const Index3 l = visits[j] - base;
            TsdfVoxel& vox = w.block->at(l.x(), l.y(), l.z());
            const float w_inc = w_incs[j];
            const float new_w = vox.weight + w_inc;
            vox.distance = (vox.distance * vox.weight + sdfs[j] * w_inc) / new_w;
            vox.weight = std::min(new_w, max_weight);
          }
          n = 0;
        };
        traverseVoxels(o_W + dir * s0, o_W + dir * s1, v, [&](int gx, int gy, int gz) {
          const unsigned lx = static_cast<unsigned>(gx - base.x());
          const unsigned ly = static_cast<unsigned>(gy - base.y());
          const unsigned lz = static_cast<unsigned>(gz - base.z());
          if ((lx | ly | lz) >= static_cast<unsigned>(kBlockSide)) return;  // outside the block
          visits[n++] = Index3(gx, gy, gz);
          if (n == kMaxVisits) apply();
        });
        apply();
      }
    }
  });

  result.changed_blocks.reserve(work.size());
  for (const Work& w : work) result.changed_blocks.push_back(w.index);
  result.stats.blocks_touched = work.size();
  result.stats.milliseconds =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
  return result;
}

}  // namespace gs::mapping
