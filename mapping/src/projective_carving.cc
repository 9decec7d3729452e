#include "projective_carving.h"

#include "parallel.h"

#include <algorithm>
#include <cmath>

namespace gs::mapping::detail {

namespace {

struct RowParams {
  float tau = 0.0f, max_z = 0.0f, min_range = 0.0f, max_len = 0.0f, clear_on = 0.0f;
  bool capped = false;
};

// One row of limits. Selects, not branches, and one depth type per instantiation, so the
// compiler vectorises it.
template <typename Depth>
void limitRow(const Depth* depth, float to_metres, const float* inv_s, int width,
              const RowParams& p, float* limit) {
  for (int u = 0; u < width; ++u) {
    const float d = static_cast<float>(depth[u]) * to_metres;
    const float cap = p.capped ? p.max_len * inv_s[u] : p.max_z;  // depth of the length cap
    const float clear = p.clear_on * std::min(p.max_z, cap);
    const bool no_return = !(d > 0.0f) || d > p.max_z;
    const float surface = d > cap ? clear : std::max(0.0f, d - p.tau * inv_s[u]);
    limit[u] = no_return ? clear : (d < p.min_range ? 0.0f : surface);
  }
}

}  // namespace

void freeSpaceLimits(const DepthFrame& f, const CarvingParams& p, FreeSpaceImage* img) {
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
    img->limit_z.resize(n);
    img->tiles_x = (f.width + FreeSpaceImage::kTile - 1) / FreeSpaceImage::kTile;
    img->tiles_y = (f.height + FreeSpaceImage::kTile - 1) / FreeSpaceImage::kTile;
    img->tile_max.resize(static_cast<std::size_t>(img->tiles_x) * img->tiles_y);
  }
  std::fill(img->tile_max.begin(), img->tile_max.end(), 0.0f);
  RowParams rp;
  rp.tau = static_cast<float>(p.tau);
  rp.max_z = static_cast<float>(p.max_z);
  rp.min_range = static_cast<float>(k.min_range);
  rp.capped = p.max_ray_length > 0.0;
  rp.max_len = rp.capped ? static_cast<float>(p.max_ray_length) : 0.0f;
  rp.clear_on = p.clearing ? 1.0f : 0.0f;
  // Tile rows are split over threads, so each tile maximum is written by one thread.
  parallelFor(static_cast<std::size_t>(img->tiles_y), p.threads,
              [&](int, std::size_t ty_begin, std::size_t ty_end) {
                const int v_begin = static_cast<int>(ty_begin) * FreeSpaceImage::kTile;
                const int v_end =
                    std::min(f.height, static_cast<int>(ty_end) * FreeSpaceImage::kTile);
                for (int v = v_begin; v < v_end; ++v) {
                  const std::size_t row = static_cast<std::size_t>(v) * f.width;
                  const float* inv_s = img->inv_ray_scale.data() + row;
                  float* limit = img->limit_z.data() + row;
                  if (f.depth_mm.empty()) {
                    limitRow(f.depth_m.data() + row, 1.0f, inv_s, f.width, rp, limit);
                  } else {
                    limitRow(f.depth_mm.data() + row, 1e-3f, inv_s, f.width, rp, limit);
                  }
                  float* tiles = img->tile_max.data() +
                                 static_cast<std::size_t>(v / FreeSpaceImage::kTile) * img->tiles_x;
                  for (int t = 0; t < img->tiles_x; ++t) {
                    const int u_end = std::min(f.width, (t + 1) * FreeSpaceImage::kTile);
                    float m = tiles[t];
                    for (int u = t * FreeSpaceImage::kTile; u < u_end; ++u)
                      m = std::max(m, limit[u]);
                    tiles[t] = m;
                  }
                }
              });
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
  const float vox = static_cast<float>(voxel);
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
        if (!(pz < img.limit_z[pixel])) continue;
        // Pixels crossing the voxel grow as 1/(r²·cos³θ) = r/z³ per r², times the 1/r² of
        // the paper's weight: 1/(r·z³), with both clamped to a voxel as the ray stage does.
        const float r = std::max(std::sqrt(px * px + py * py + pz * pz), vox);
        const float zc = std::max(pz, vox);
        weights[i] = cross_pixels / (r * zc * zc * zc);
        any = true;
      }
    }
  return any;
}

}  // namespace gs::mapping::detail
