#include "projective_integration.h"

#include "parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>

// The pixel scan and the voxel updates are compute-bound at SSE2 width, so their bodies are
// compiled three times, for SSE2 (the x86-64 baseline), AVX2 and AVX-512, and pickIsa chooses
// per frame: the widest the CPU has, or the one TsdfIntegratorConfig::pixel_kernel asks for
// (tests compare them). Same operations per lane (no FMA contraction, see CMakeLists), so the
// same map whichever runs. Explicit variants rather than target_clones: the clones dispatch
// through an ifunc that cannot be overridden, so no test could run the SSE2 build on this CPU.
// Not under ThreadSanitizer, which kept only the baseline build before and does still.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_THREAD__)
#define GS_PIXEL_VARIANTS 1
#endif

namespace gs::mapping::detail {
namespace {

struct RowParams {
  float tau = 0.0f, max_z = 0.0f, min_range = 0.0f, free_reach = 0.0f;
  float max_len2 = 0.0f;  // squared length cap; +inf for none
  bool clear_on = false;
};

// One row of the pixel scan: raises col_reach[u] to the depth pixel u's update reaches and adds
// the row's surface and clearing counts. Bitwise logic and selects, not branches, one depth type
// per instantiation and no FP traps (CMakeLists), so the compiler vectorises it.
template <typename Depth>
[[gnu::always_inline]] inline void scanRowBody(const Depth* depth, float to_metres, const float* x2,
                                               float y2, int width, const RowParams& p,
                                               float* col_reach, std::size_t* n_surface,
                                               std::size_t* n_clearing) {
  unsigned surface = 0, clearing = 0;
  const unsigned clear_on = p.clear_on ? 1u : 0u;
  for (int u = 0; u < width; ++u) {
    const float d = static_cast<float>(depth[u]) * to_metres;
    const unsigned in_range = (d > 0.0f) & (d <= p.max_z);  // NaN: no return
    const unsigned near = d < p.min_range;
    // A return beyond the length cap: d·|(x, y, 1)| > max_ray_length.
    const unsigned capped = in_range & !near & (d * d * (x2[u] + y2 + 1.0f) > p.max_len2);
    const unsigned is_surface = in_range & !near & !capped;
    const unsigned is_clearing = ((in_range ^ 1u) | capped) & clear_on;
    const float reach = is_surface ? d + p.tau : (is_clearing ? p.free_reach : 0.0f);
    col_reach[u] = std::max(col_reach[u], reach);
    surface += is_surface;
    clearing += is_clearing;
  }
  *n_surface += surface;
  *n_clearing += clearing;
}

// The per-voxel update of blockUpdates for one depth type.
template <typename Depth>
[[gnu::always_inline]] inline bool blockUpdatesBody(const BlockIndex& b, const Depth* depth,
                                                    float to_metres, const DepthFrame& f,
                                                    const ProjectiveParams& params, double voxel,
                                                    float* weights, float* distances) {
  const CameraIntrinsics& k = f.intrinsics;
  const Eigen::Matrix3d R_C_W = f.T_W_C.linear().transpose();
  const Eigen::Vector3d o_W = f.T_W_C.translation();
  // Falloff-weighted cross-section of a voxel, (pi/3)·R², times the pixel density fx·fy.
  const double radius = kFalloffScale * 0.5 * std::sqrt(3.0) * voxel;
  const float cross_pixels =
      static_cast<float>((3.14159265358979323846 / 3.0) * radius * radius * k.fx * k.fy);
  const Eigen::Vector3d first_W =
      (b.cast<double>() * kBlockSide).array() * voxel + 0.5 * voxel;  // voxel (0,0,0) centre
  const Eigen::Vector3f step_x = (R_C_W.col(0) * voxel).cast<float>();
  const Eigen::Vector3f step_y = (R_C_W.col(1) * voxel).cast<float>();
  const Eigen::Vector3f step_z = (R_C_W.col(2) * voxel).cast<float>();
  const Eigen::Vector3f first_C = (R_C_W * (first_W - o_W)).cast<float>();
  const float fx = static_cast<float>(k.fx), fy = static_cast<float>(k.fy);
  const float cu = static_cast<float>(k.cx) + 0.5f, cv = static_cast<float>(k.cy) + 0.5f;
  const float w = static_cast<float>(f.width), h = static_cast<float>(f.height);
  const float vox = static_cast<float>(voxel), tau = static_cast<float>(params.tau);
  const float max_z = static_cast<float>(params.max_z);
  const float min_range = static_cast<float>(k.min_range);
  const float max_len = params.max_ray_length > 0.0 ? static_cast<float>(params.max_ray_length)
                                                    : std::numeric_limits<float>::infinity();
  const unsigned clearing = params.clearing, carving = params.carving;
  const int width = f.width;
  unsigned any = 0;
  const float ox = first_C.x(), oy = first_C.y(), oz = first_C.z();
  const float xx = step_x.x(), xy = step_x.y(), xz = step_x.z();
  const float yx = step_y.x(), yy = step_y.y(), yz = step_y.z();
  const float zx = step_z.x(), zy = step_z.y(), zz = step_z.z();
  // Flat, branch-free loops (selects), so that they vectorise: project the voxels, gather
  // their pixels' depths (scalar: no gather instruction for 16-bit depths), update.
  alignas(64) float cam[3][kVoxelsPerBlock];
  alignas(64) int pixel[kVoxelsPerBlock];
  alignas(64) float depth_of[kVoxelsPerBlock];
  for (int i = 0; i < kVoxelsPerBlock; ++i) {
    const float x = static_cast<float>(i % kBlockSide);
    const float y = static_cast<float>((i / kBlockSide) % kBlockSide);
    const float z = static_cast<float>(i / (kBlockSide * kBlockSide));
    const float px = ox + yx * y + zx * z + xx * x;
    const float py = oy + yy * y + zy * z + xy * x;
    const float pz = oz + yz * y + zz * z + xz * x;
    const unsigned in_front = pz > 0.0f;
    const float inv_z = 1.0f / (in_front ? pz : 1.0f);
    const float fu = fx * px * inv_z + cu, fv = fy * py * inv_z + cv;
    const unsigned in_image = in_front & (fu >= 0.0f) & (fv >= 0.0f) & (fu < w) & (fv < h);
    const int iu = static_cast<int>(in_image ? fu : 0.0f);
    const int iv = static_cast<int>(in_image ? fv : 0.0f);
    pixel[i] = in_image ? iv * width + iu : -1;
    cam[0][i] = px;
    cam[1][i] = py;
    cam[2][i] = pz;
  }
  for (int i = 0; i < kVoxelsPerBlock; ++i)
    depth_of[i] = pixel[i] < 0 ? -1.0f : static_cast<float>(depth[pixel[i]]) * to_metres;
  for (int i = 0; i < kVoxelsPerBlock; ++i) {
    const float px = cam[0][i], py = cam[1][i], pz = cam[2][i], d = depth_of[i];
    const unsigned in_image = pixel[i] >= 0;
    const float r_true = std::sqrt(px * px + py * py + pz * pz);
    // The return seen along this voxel's ray lies at depth d, i.e. at length d·r/z.
    const float len = d * (r_true / (in_image ? pz : 1.0f));
    const unsigned no_return = !(d > 0.0f) | (d > max_z);
    const unsigned too_near = !no_return & (d < min_range);            // the ray stage drops it
    const unsigned capped = !no_return & !too_near & (len > max_len);  // clears up to the cap
    // Free up to max range and the length cap, along this voxel's ray.
    const unsigned frees = (no_return | capped) & clearing & (pz < max_z) & (r_true < max_len);
    const float band = len - r_true;
    const unsigned surface =
        !no_return & !too_near & !capped & (band >= -tau) & (carving | (band <= tau));
    const unsigned update = in_image & (frees | surface);
    // Clamped to a voxel as the ray stage clamps its distances.
    const float r = std::max(r_true, vox);
    const float zc = std::max(pz, vox);
    weights[i] = update ? cross_pixels / (r * zc * zc * zc) : 0.0f;
    distances[i] = surface ? std::min(band, tau) : tau;
    any |= update;
  }
  return any != 0;
}

// The variants: each inlines the body into a function built for its instruction set.
#define GS_PIXEL_VARIANT(suffix, attributes)                                                      \
  template <typename Depth>                                                                       \
  attributes void scanRow##suffix(const Depth* depth, float to_metres, const float* x2, float y2, \
                                  int width, const RowParams& p, float* col_reach,                \
                                  std::size_t* n_surface, std::size_t* n_clearing) {              \
    scanRowBody(depth, to_metres, x2, y2, width, p, col_reach, n_surface, n_clearing);            \
  }                                                                                               \
  template <typename Depth>                                                                       \
  attributes bool blockUpdates##suffix(const BlockIndex& b, const Depth* depth, float to_metres,  \
                                       const DepthFrame& f, const ProjectiveParams& params,       \
                                       double voxel, float* weights, float* distances) {          \
    return blockUpdatesBody(b, depth, to_metres, f, params, voxel, weights, distances);           \
  }
GS_PIXEL_VARIANT(Sse2, )
#ifdef GS_PIXEL_VARIANTS
GS_PIXEL_VARIANT(Avx2, __attribute__((target("avx2"))))
GS_PIXEL_VARIANT(Avx512, __attribute__((target("avx512f"))))
#endif
#undef GS_PIXEL_VARIANT

template <typename Depth>
void scanRow(PixelKernel isa, const Depth* depth, float to_metres, const float* x2, float y2,
             int width, const RowParams& p, float* col_reach, std::size_t* n_surface,
             std::size_t* n_clearing) {
#ifdef GS_PIXEL_VARIANTS
  if (isa == PixelKernel::kAvx512)
    return scanRowAvx512(depth, to_metres, x2, y2, width, p, col_reach, n_surface, n_clearing);
  if (isa == PixelKernel::kAvx2)
    return scanRowAvx2(depth, to_metres, x2, y2, width, p, col_reach, n_surface, n_clearing);
#endif
  (void)isa;
  scanRowSse2(depth, to_metres, x2, y2, width, p, col_reach, n_surface, n_clearing);
}

template <typename Depth>
bool blockUpdatesT(PixelKernel isa, const BlockIndex& b, const Depth* depth, float to_metres,
                   const DepthFrame& f, const ProjectiveParams& params, double voxel,
                   float* weights, float* distances) {
#ifdef GS_PIXEL_VARIANTS
  if (isa == PixelKernel::kAvx512)
    return blockUpdatesAvx512(b, depth, to_metres, f, params, voxel, weights, distances);
  if (isa == PixelKernel::kAvx2)
    return blockUpdatesAvx2(b, depth, to_metres, f, params, voxel, weights, distances);
#endif
  (void)isa;
  return blockUpdatesSse2(b, depth, to_metres, f, params, voxel, weights, distances);
}

}  // namespace

PixelKernel projectiveKernel(PixelKernel want) {
#ifdef GS_PIXEL_VARIANTS
  static const bool avx512 = __builtin_cpu_supports("avx512f");
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (want == PixelKernel::kScalar || want == PixelKernel::kSse2) return PixelKernel::kSse2;
  if (want != PixelKernel::kAvx2 && avx512) return PixelKernel::kAvx512;
  return avx2 ? PixelKernel::kAvx2 : PixelKernel::kSse2;
#else
  (void)want;
  return PixelKernel::kSse2;
#endif
}

void scanPixels(const DepthFrame& f, const ProjectiveParams& p, ProjectiveImage* img) {
  const CameraIntrinsics& k = f.intrinsics;
  if (img->width != f.width || img->height != f.height || img->k.fx != k.fx || img->k.fy != k.fy ||
      img->k.cx != k.cx || img->k.cy != k.cy) {
    img->width = f.width;
    img->height = f.height;
    img->k = k;
    img->x2_of_u.resize(static_cast<std::size_t>(f.width));
    for (int u = 0; u < f.width; ++u) {
      const double x = (u - k.cx) / k.fx;
      img->x2_of_u[static_cast<std::size_t>(u)] = static_cast<float>(x * x);
    }
    img->tiles_x = (f.width + ProjectiveImage::kTile - 1) / ProjectiveImage::kTile;
    img->tiles_y = (f.height + ProjectiveImage::kTile - 1) / ProjectiveImage::kTile;
    img->tile_reach.resize(static_cast<std::size_t>(img->tiles_x) * img->tiles_y);
  }
  RowParams rp;
  rp.tau = static_cast<float>(p.tau);
  rp.max_z = static_cast<float>(p.max_z);
  rp.min_range = static_cast<float>(k.min_range);
  const bool capped = p.max_ray_length > 0.0;
  rp.max_len2 = capped ? static_cast<float>(p.max_ray_length * p.max_ray_length)
                       : std::numeric_limits<float>::infinity();
  rp.clear_on = p.clearing;
  rp.free_reach = static_cast<float>(capped ? std::min(p.max_z, p.max_ray_length) : p.max_z);
  // ~0.27 ns per pixel on one core (AVX-512): a thread per million pixels.
  const int threads = threadsFor(static_cast<std::size_t>(f.width) * f.height,
                                 static_cast<std::size_t>(1e6 * p.thread_grain), p.threads);
  std::vector<std::size_t> surface(static_cast<std::size_t>(threads), 0);
  std::vector<std::size_t> clearing(static_cast<std::size_t>(threads), 0);
  // Tile rows are split over threads, so each tile is written by one thread.
  parallelFor(static_cast<std::size_t>(img->tiles_y), threads,
              [&](int t, std::size_t ty_begin, std::size_t ty_end) {
                std::vector<float> col_reach(static_cast<std::size_t>(f.width));
                std::size_t* ns = &surface[static_cast<std::size_t>(t)];
                std::size_t* nc = &clearing[static_cast<std::size_t>(t)];
                for (std::size_t ty = ty_begin; ty < ty_end; ++ty) {
                  std::fill(col_reach.begin(), col_reach.end(), 0.0f);
                  const int v_begin = static_cast<int>(ty) * ProjectiveImage::kTile;
                  const int v_end = std::min(f.height, v_begin + ProjectiveImage::kTile);
                  for (int v = v_begin; v < v_end; ++v) {
                    const std::size_t row = static_cast<std::size_t>(v) * f.width;
                    const float y = static_cast<float>((v - k.cy) / k.fy);
                    if (f.depth_mm.empty()) {
                      scanRow(p.kernel, f.depth_m.data() + row, 1.0f, img->x2_of_u.data(), y * y,
                              f.width, rp, col_reach.data(), ns, nc);
                    } else {
                      scanRow(p.kernel, f.depth_mm.data() + row, 1e-3f, img->x2_of_u.data(), y * y,
                              f.width, rp, col_reach.data(), ns, nc);
                    }
                  }
                  float* tiles = img->tile_reach.data() + ty * img->tiles_x;
                  for (int tx = 0; tx < img->tiles_x; ++tx) {
                    const int u_end = std::min(f.width, (tx + 1) * ProjectiveImage::kTile);
                    float m = 0.0f;
                    for (int u = tx * ProjectiveImage::kTile; u < u_end; ++u)
                      m = std::max(m, col_reach[static_cast<std::size_t>(u)]);
                    tiles[tx] = m;
                  }
                }
              });
  img->surface_pixels = img->clearing_pixels = 0;
  for (int t = 0; t < threads; ++t) {
    img->surface_pixels += surface[static_cast<std::size_t>(t)];
    img->clearing_pixels += clearing[static_cast<std::size_t>(t)];
  }
}

std::vector<BlockIndex> frustumBlocks(const DepthFrame& f, const ProjectiveImage& img,
                                      double block_size) {
  std::vector<BlockIndex> out;
  float max_reach = 0.0f;
  for (float t : img.tile_reach) max_reach = std::max(max_reach, t);
  if (!(max_reach > 0.0f)) return out;
  const CameraIntrinsics& k = f.intrinsics;
  const Eigen::Matrix3d R = f.T_W_C.linear();
  const Eigen::Matrix3d R_C_W = R.transpose();
  const Eigen::Vector3d o_W = f.T_W_C.translation();
  // Frustum corners at the largest reach, for the world box to scan.
  const double u_lo = -0.5, u_hi = f.width - 0.5, v_lo = -0.5, v_hi = f.height - 0.5;
  Eigen::Vector3d lo = o_W, hi = o_W;
  for (double u : {u_lo, u_hi})
    for (double v : {v_lo, v_hi}) {
      const Eigen::Vector3d c =
          o_W + R * (Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0) * max_reach);
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
  const double rho = 0.5 * std::sqrt(3.0) * block_size;  // block bounding radius
  const Eigen::Vector3i b_lo = (lo.array() / block_size).floor().cast<int>();
  const Eigen::Vector3i b_hi = (hi.array() / block_size).floor().cast<int>();
  for (int bz = b_lo.z(); bz <= b_hi.z(); ++bz)
    for (int by = b_lo.y(); by <= b_hi.y(); ++by)
      for (int bx = b_lo.x(); bx <= b_hi.x(); ++bx) {
        const Eigen::Vector3d c_W = (Eigen::Vector3d(bx, by, bz).array() + 0.5) * block_size;
        const Eigen::Vector3d c = R_C_W * (c_W - o_W);
        if (c.z() < -rho || c.z() - rho >= max_reach) continue;
        // Image rectangle the bounding sphere can cover; a sphere reaching the camera plane
        // may cover any pixel.
        int u0 = 0, u1 = f.width - 1, v0 = 0, v1 = f.height - 1;
        if (c.z() > rho) {
          // The sphere subtends at most asin(rho/|c|) around its centre's direction; bound
          // the projected extent by rho/(z - rho) in normalised coordinates.
          const double spread = rho / (c.z() - rho);
          const double xn = c.x() / c.z(), yn = c.y() / c.z();
          const double ru = k.fx * (spread * (1.0 + std::abs(xn))),
                       rv = k.fy * (spread * (1.0 + std::abs(yn)));
          const double pu = k.fx * xn + k.cx, pv = k.fy * yn + k.cy;
          if (pu + ru < u_lo || pu - ru > u_hi || pv + rv < v_lo || pv - rv > v_hi) continue;
          u0 = std::max(0, static_cast<int>(std::floor(pu - ru)));
          u1 = std::min(f.width - 1, static_cast<int>(std::ceil(pu + ru)));
          v0 = std::max(0, static_cast<int>(std::floor(pv - rv)));
          v1 = std::min(f.height - 1, static_cast<int>(std::ceil(pv + rv)));
        }
        float tile_max = 0.0f;
        for (int ty = v0 / ProjectiveImage::kTile; ty <= v1 / ProjectiveImage::kTile; ++ty)
          for (int tx = u0 / ProjectiveImage::kTile; tx <= u1 / ProjectiveImage::kTile; ++tx)
            tile_max =
                std::max(tile_max, img.tile_reach[static_cast<std::size_t>(ty) * img.tiles_x + tx]);
        if (c.z() - rho >= tile_max) continue;
        out.emplace_back(bx, by, bz);
      }
  return out;  // scanned z, y, x ascending: Index3Less order
}

bool blockUpdates(const BlockIndex& b, const DepthFrame& f, const ProjectiveParams& params,
                  double voxel, float* weights, float* distances) {
  if (f.depth_mm.empty())
    return blockUpdatesT(params.kernel, b, f.depth_m.data(), 1.0f, f, params, voxel, weights,
                         distances);
  return blockUpdatesT(params.kernel, b, f.depth_mm.data(), 1e-3f, f, params, voxel, weights,
                       distances);
}

}  // namespace gs::mapping::detail
