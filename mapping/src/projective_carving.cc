#include "projective_carving.h"

#include "parallel.h"

#include <algorithm>
#include <cmath>

namespace gs::mapping::detail {
namespace {

// Nearest pixel of a camera-frame point in front of the camera; false outside the image.
inline bool pixelOf(double x_c, double y_c, double z_c, const CameraIntrinsics& k, int width,
                    int height, int* u, int* v) {
  const double inv_z = 1.0 / z_c;
  const double fu = k.fx * x_c * inv_z + k.cx + 0.5;
  const double fv = k.fy * y_c * inv_z + k.cy + 0.5;
  if (!(fu >= 0.0 && fv >= 0.0 && fu < width && fv < height)) return false;
  *u = static_cast<int>(fu);
  *v = static_cast<int>(fv);
  return true;
}

}  // namespace

FreeSpaceImage freeSpaceLimits(const DepthFrame& f, const CarvingParams& p) {
  FreeSpaceImage img;
  img.width = f.width;
  img.height = f.height;
  img.limit_z.assign(static_cast<std::size_t>(f.width) * f.height, 0.0f);
  img.tiles_x = (f.width + FreeSpaceImage::kTile - 1) / FreeSpaceImage::kTile;
  img.tiles_y = (f.height + FreeSpaceImage::kTile - 1) / FreeSpaceImage::kTile;
  img.tile_max.assign(static_cast<std::size_t>(img.tiles_x) * img.tiles_y, 0.0f);
  const CameraIntrinsics& k = f.intrinsics;
  // Tile rows are split over threads, so each tile maximum is written by one thread.
  parallelFor(
      static_cast<std::size_t>(img.tiles_y), p.threads,
      [&](int, std::size_t ty_begin, std::size_t ty_end) {
        const int v_begin = static_cast<int>(ty_begin) * FreeSpaceImage::kTile;
        const int v_end = std::min(f.height, static_cast<int>(ty_end) * FreeSpaceImage::kTile);
        for (int v = v_begin; v < v_end; ++v) {
          const double y = (v - k.cy) / k.fy;
          float* tile_row =
              &img.tile_max[static_cast<std::size_t>(v / FreeSpaceImage::kTile * img.tiles_x)];
          for (int u = 0; u < f.width; ++u) {
            const std::size_t i = static_cast<std::size_t>(v) * f.width + u;
            double d =
                f.depth_mm.empty() ? static_cast<double>(f.depth_m[i]) : f.depth_mm[i] * 1e-3;
            const double x = (u - k.cx) / k.fx;
            const double s = std::sqrt(x * x + y * y + 1.0);  // ray length per depth
            double limit = 0.0;
            if (!(d > 0.0) || d > p.max_z) {  // no return: clear to max range
              limit = p.clearing ? p.max_z : 0.0;
              if (p.clearing && p.max_ray_length > 0.0)
                limit = std::min(limit, p.max_ray_length / s);
            } else if (d >= k.min_range) {
              if (p.max_ray_length > 0.0 && d * s > p.max_ray_length) {
                limit = p.clearing ? p.max_ray_length / s : 0.0;
              } else {
                limit = std::max(0.0, d - p.tau / s);
              }
            }
            img.limit_z[i] = static_cast<float>(limit);
            float& t = tile_row[u / FreeSpaceImage::kTile];
            t = std::max(t, static_cast<float>(limit));
          }
        }
      });
  return img;
}

std::vector<BlockIndex> frustumBlocks(const DepthFrame& f, const FreeSpaceImage& img,
                                      double block_size) {
  std::vector<BlockIndex> out;
  float max_limit = 0.0f;
  for (float t : img.tile_max) max_limit = std::max(max_limit, t);
  if (!(max_limit > 0.0f)) return out;
  const CameraIntrinsics& k = f.intrinsics;
  const Eigen::Matrix3d R = f.T_W_C.linear();
  const Eigen::Matrix3d R_C_W = R.transpose();
  const Eigen::Vector3d o_W = f.T_W_C.translation();
  // Frustum corners at the largest limit, for the world box to scan.
  const double u_lo = -0.5, u_hi = f.width - 0.5, v_lo = -0.5, v_hi = f.height - 0.5;
  Eigen::Vector3d lo = o_W, hi = o_W;
  for (double u : {u_lo, u_hi})
    for (double v : {v_lo, v_hi}) {
      const Eigen::Vector3d c =
          o_W + R * (Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0) * max_limit);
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
        if (c.z() < -rho || c.z() - rho >= max_limit) continue;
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
        float tile_limit = 0.0f;
        for (int ty = v0 / FreeSpaceImage::kTile; ty <= v1 / FreeSpaceImage::kTile; ++ty)
          for (int tx = u0 / FreeSpaceImage::kTile; tx <= u1 / FreeSpaceImage::kTile; ++tx)
            tile_limit =
                std::max(tile_limit, img.tile_max[static_cast<std::size_t>(ty) * img.tiles_x + tx]);
        if (c.z() - rho >= tile_limit) continue;
        out.emplace_back(bx, by, bz);
      }
  return out;  // scanned z, y, x ascending: Index3Less order
}

bool freeSpaceWeights(const BlockIndex& b, const DepthFrame& f, const FreeSpaceImage& img,
                      double voxel, float* weights) {
  const CameraIntrinsics& k = f.intrinsics;
  const Eigen::Matrix3d R_C_W = f.T_W_C.linear().transpose();
  const Eigen::Vector3d o_W = f.T_W_C.translation();
  // Falloff-weighted cross-section of a voxel, (pi/3)·R², times the pixel density fx·fy.
  const double radius = kFalloffScale * 0.5 * std::sqrt(3.0) * voxel;
  const double cross_pixels = (3.14159265358979323846 / 3.0) * radius * radius * k.fx * k.fy;
  const Eigen::Vector3d first_W =
      (b.cast<double>() * kBlockSide).array() * voxel + 0.5 * voxel;  // voxel (0,0,0) centre
  const Eigen::Vector3d step_x = R_C_W.col(0) * voxel, step_y = R_C_W.col(1) * voxel,
                        step_z = R_C_W.col(2) * voxel;
  const Eigen::Vector3d first_C = R_C_W * (first_W - o_W);
  bool any = false;
  int i = 0;
  for (int z = 0; z < kBlockSide; ++z)
    for (int y = 0; y < kBlockSide; ++y) {
      Eigen::Vector3d p = first_C + step_y * y + step_z * z;
      for (int x = 0; x < kBlockSide; ++x, ++i, p += step_x) {
        weights[i] = 0.0f;
        int u, v;
        if (!(p.z() > 0.0) || !pixelOf(p.x(), p.y(), p.z(), k, img.width, img.height, &u, &v))
          continue;
        if (!(p.z() < img.limit_z[static_cast<std::size_t>(v) * img.width + u])) continue;
        // Pixels crossing the voxel grow as 1/(r²·cos³θ) = r/z³ per r², times the 1/r² of
        // the paper's weight: 1/(r·z³), with both clamped to a voxel as the ray stage does.
        const double r = std::max(p.norm(), voxel);
        const double zc = std::max(p.z(), voxel);
        weights[i] = static_cast<float>(cross_pixels / (r * zc * zc * zc));
        any = true;
      }
    }
  return any;
}

}  // namespace gs::mapping::detail
