#include "projective_integration.h"

#include "parallel.h"

#include <algorithm>
#include <cmath>

namespace gs::mapping::detail {
namespace {

struct RowParams {
  float tau = 0.0f, max_z = 0.0f, min_range = 0.0f, max_len = 0.0f, clear_on = 0.0f;
  bool capped = false;
};

// One row of the classification. Selects, not branches, and one depth type per instantiation,
// so the compiler vectorises it. Returns the row's surface and clearing pixel counts.
template <typename Depth>
void classifyRow(const Depth* depth, float to_metres, const float* inv_s, int width,
                 const RowParams& p, float* return_length, float* free_depth, float* reach,
                 std::size_t* n_surface, std::size_t* n_clearing) {
  std::size_t surface = 0, clearing = 0;
  for (int u = 0; u < width; ++u) {
    const float d = static_cast<float>(depth[u]) * to_metres;
    const float cap = p.capped ? p.max_len * inv_s[u] : p.max_z;  // depth of the length cap
    const bool no_return = !(d > 0.0f) || d > p.max_z;
    const bool too_near = !no_return && d < p.min_range;
    const bool capped = !no_return && !too_near && d > cap;  // a return beyond the length cap
    const bool is_surface = !no_return && !too_near && !capped;
    const bool is_clearing = (no_return || capped) && p.clear_on > 0.0f;
    const float len = d / inv_s[u];
    return_length[u] = is_surface ? len : 0.0f;
    free_depth[u] = is_clearing ? std::min(p.max_z, cap) : 0.0f;
    reach[u] = is_surface ? d + p.tau * inv_s[u] : free_depth[u];
    surface += is_surface;
    clearing += is_clearing;
  }
  *n_surface += surface;
  *n_clearing += clearing;
}

}  // namespace

void classifyPixels(const DepthFrame& f, const ProjectiveParams& p, ProjectiveImage* img) {
  const CameraIntrinsics& k = f.intrinsics;
  const std::size_t n = static_cast<std::size_t>(f.width) * f.height;
  if (img->width != f.width || img->height != f.height || img->scale_k.fx != k.fx ||
      img->scale_k.fy != k.fy || img->scale_k.cx != k.cx || img->scale_k.cy != k.cy) {
    img->width = f.width;
    img->height = f.height;
    img->scale_k = k;
    img->inv_ray_scale.resize(n);
    for (int v = 0; v < f.height; ++v) {
      const double y = (v - k.cy) / k.fy;
      for (int u = 0; u < f.width; ++u) {
        const double x = (u - k.cx) / k.fx;
        img->inv_ray_scale[static_cast<std::size_t>(v) * f.width + u] =
            static_cast<float>(1.0 / std::sqrt(x * x + y * y + 1.0));
      }
    }
    img->return_length.resize(n);
    img->free_depth.resize(n);
    img->tiles_x = (f.width + ProjectiveImage::kTile - 1) / ProjectiveImage::kTile;
    img->tiles_y = (f.height + ProjectiveImage::kTile - 1) / ProjectiveImage::kTile;
    img->tile_reach.resize(static_cast<std::size_t>(img->tiles_x) * img->tiles_y);
  }
  std::fill(img->tile_reach.begin(), img->tile_reach.end(), 0.0f);
  RowParams rp;
  rp.tau = static_cast<float>(p.tau);
  rp.max_z = static_cast<float>(p.max_z);
  rp.min_range = static_cast<float>(k.min_range);
  rp.capped = p.max_ray_length > 0.0;
  rp.max_len = rp.capped ? static_cast<float>(p.max_ray_length) : 0.0f;
  rp.clear_on = p.clearing ? 1.0f : 0.0f;
  const int threads = std::max(1, p.threads);
  std::vector<std::size_t> surface(static_cast<std::size_t>(threads), 0);
  std::vector<std::size_t> clearing(static_cast<std::size_t>(threads), 0);
  // Tile rows are split over threads, so each tile is written by one thread.
  parallelFor(
      static_cast<std::size_t>(img->tiles_y), threads,
      [&](int t, std::size_t ty_begin, std::size_t ty_end) {
        std::vector<float> reach(static_cast<std::size_t>(f.width));
        const int v_begin = static_cast<int>(ty_begin) * ProjectiveImage::kTile;
        const int v_end = std::min(f.height, static_cast<int>(ty_end) * ProjectiveImage::kTile);
        for (int v = v_begin; v < v_end; ++v) {
          const std::size_t row = static_cast<std::size_t>(v) * f.width;
          const float* inv_s = img->inv_ray_scale.data() + row;
          float* len = img->return_length.data() + row;
          float* free_d = img->free_depth.data() + row;
          std::size_t* ns = &surface[static_cast<std::size_t>(t)];
          std::size_t* nc = &clearing[static_cast<std::size_t>(t)];
          if (f.depth_mm.empty()) {
            classifyRow(f.depth_m.data() + row, 1.0f, inv_s, f.width, rp, len, free_d, reach.data(),
                        ns, nc);
          } else {
            classifyRow(f.depth_mm.data() + row, 1e-3f, inv_s, f.width, rp, len, free_d,
                        reach.data(), ns, nc);
          }
          float* tiles = img->tile_reach.data() +
                         static_cast<std::size_t>(v / ProjectiveImage::kTile) * img->tiles_x;
          for (int tx = 0; tx < img->tiles_x; ++tx) {
            const int u_end = std::min(f.width, (tx + 1) * ProjectiveImage::kTile);
            float m = tiles[tx];
            for (int u = tx * ProjectiveImage::kTile; u < u_end; ++u)
              m = std::max(m, reach[static_cast<std::size_t>(u)]);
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

bool blockUpdates(const BlockIndex& b, const DepthFrame& f, const ProjectiveImage& img,
                  double voxel, double tau, bool carving, float* weights, float* distances) {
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
  const float w = static_cast<float>(img.width), h = static_cast<float>(img.height);
  const float vox = static_cast<float>(voxel), tau_f = static_cast<float>(tau);
  bool any = false;
  int i = 0;
  for (int z = 0; z < kBlockSide; ++z)
    for (int y = 0; y < kBlockSide; ++y) {
      const Eigen::Vector3f row =
          first_C + step_y * static_cast<float>(y) + step_z * static_cast<float>(z);
      for (int x = 0; x < kBlockSide; ++x, ++i) {
        const float px = row.x() + step_x.x() * x, py = row.y() + step_x.y() * x,
                    pz = row.z() + step_x.z() * x;
        weights[i] = 0.0f;
        if (!(pz > 0.0f)) continue;
        const float inv_z = 1.0f / pz;
        const float fu = fx * px * inv_z + cu, fv = fy * py * inv_z + cv;
        if (!(fu >= 0.0f && fv >= 0.0f && fu < w && fv < h)) continue;
        const std::size_t pixel =
            static_cast<std::size_t>(static_cast<int>(fv)) * img.width + static_cast<int>(fu);
        const float r_true = std::sqrt(px * px + py * py + pz * pz);
        float sdf;
        if (img.return_length[pixel] > 0.0f) {
          sdf = img.return_length[pixel] - r_true;
          if (sdf < -tau_f || (!carving && sdf > tau_f)) continue;
          sdf = std::min(sdf, tau_f);
        } else if (pz < img.free_depth[pixel]) {
          sdf = tau_f;
        } else {
          continue;
        }
        // Clamped to a voxel as the ray stage clamps its distances.
        const float r = std::max(r_true, vox);
        const float zc = std::max(pz, vox);
        weights[i] = cross_pixels / (r * zc * zc * zc);
        distances[i] = sdf;
        any = true;
      }
    }
  return any;
}

}  // namespace gs::mapping::detail
