// Pixel stage of the TSDF integrator: bundle keys, fixed-point sums and the vector row kernels
// (SSE2, and AVX-512 where the CPU has it). Every kernel does the scalar path's operations in
// the same order per lane, so the bundles, and the map, are bit-identical whichever runs.
#pragma once

#include "gs/mapping/tsdf_integrator.h"
#include "integrator_detail.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#include <immintrin.h>
#define GS_INTEGRATOR_AVX512 1
#endif

namespace gs::mapping::detail {

// Packs a grid index into 63 bits (21 per axis, ±1M cells); bit 63 flags clearing rays.
constexpr int kKeyBits = 21;
constexpr std::int64_t kKeyOffset = std::int64_t{1} << (kKeyBits - 1);
constexpr std::uint64_t kKeyMask = (std::uint64_t{1} << kKeyBits) - 1;
constexpr std::uint64_t kClearingBit = std::uint64_t{1} << 63;

std::uint64_t packKey(const Index3& i) {
  return (static_cast<std::uint64_t>(i.x() + kKeyOffset) & kKeyMask) |
         ((static_cast<std::uint64_t>(i.y() + kKeyOffset) & kKeyMask) << kKeyBits) |
         ((static_cast<std::uint64_t>(i.z() + kKeyOffset) & kKeyMask) << (2 * kKeyBits));
}

Index3 unpackKey(std::uint64_t k) {
  return {
      static_cast<int>(static_cast<std::int64_t>(k & kKeyMask) - kKeyOffset),
      static_cast<int>(static_cast<std::int64_t>((k >> kKeyBits) & kKeyMask) - kKeyOffset),
      static_cast<int>(static_cast<std::int64_t>((k >> (2 * kKeyBits)) & kKeyMask) - kKeyOffset)};
}

// End points are summed in fixed point (2^-20 m) so that bundle means do not depend on the
// order (and therefore the thread split) in which pixels are accumulated.
constexpr double kFixedScale = 1048576.0;
struct Accum {
  std::int64_t sum[3] = {0, 0, 0};
  std::uint32_t count = 0;
};

// The kernel that runs: the one asked for, else the next narrower one the build and the CPU
// have. The vector kernels need |coordinate| · 2^20 < 2^51 for their exact int64 conversion
// (and voxel indices well inside int32, so floor never overflows).
inline PixelKernel pickKernel(PixelKernel want, const Eigen::Vector3d& o_W, double max_range,
                              double inv_v) {
#ifdef GS_INTEGRATOR_SSE2
  const double reach = o_W.cwiseAbs().maxCoeff() + max_range;
  if (want == PixelKernel::kScalar || !(reach < 1.0e6 && reach * inv_v < 1.0e9))
    return PixelKernel::kScalar;
#ifdef GS_INTEGRATOR_AVX512
  static const bool has_avx512 =
      __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
  if ((want == PixelKernel::kAuto || want == PixelKernel::kAvx512) && has_avx512)
    return PixelKernel::kAvx512;
#endif
  return PixelKernel::kSse2;
#else
  (void)want, (void)o_W, (void)max_range, (void)inv_v;
  return PixelKernel::kScalar;
#endif
}

struct RowClass {
  double min_range, max_z, max_ray_length;  // max_ray_length <= 0: no cap
  bool clearing_on;
};

// Depth, kind (0 skip, 1 surface, 2 clearing) and length scale of each pixel of a row, for the
// vector kernels: the scalar path's decisions in its own expressions, so that both agree on
// every pixel. A ray longer than max_ray_length becomes a clearing ray cut to that length (its
// camera-frame end point times max_ray_length / length; 1 for the others). The exact length is
// computed only where the row's largest length factor says the cap may be exceeded; 1e-9
// covers the rounding of the length, so no pixel the scalar path cuts is missed.
template <typename Depth>
void classifyRow(const Depth* depth, double to_metres, const double* x_of_u, int width, double y,
                 const RowClass& c, double* ds, std::uint8_t* kinds, double* scales,
                 std::size_t* n_surface, std::size_t* n_clearing) {
  double check_above = std::numeric_limits<double>::infinity();
  if (c.max_ray_length > 0.0 && width > 0) {
    const double x_first = x_of_u[0], x_last = x_of_u[width - 1];
    const double max_x2 = std::max(x_first * x_first, x_last * x_last);
    check_above = c.max_ray_length / (std::sqrt(1.0 + max_x2 + y * y) * (1.0 + 1e-9));
  }
  std::size_t surface = 0, clearing = 0;
  for (int u = 0; u < width; ++u) {
    double d = static_cast<double>(depth[u]) * to_metres;  // exact for to_metres = 1
    std::uint8_t kind = 1;
    if (!(d > 0.0) || d > c.max_z) {
      kind = c.clearing_on ? 2 : 0;
      d = c.max_z;
    } else if (d < c.min_range) {
      kind = 0;
    }
    double scale = 1.0;
    if (kind != 0 && d > check_above) {
      const double x = x_of_u[u];
      const Eigen::Vector3d p_C(x * d, y * d, d);
      const double len = p_C.norm();
      if (len > c.max_ray_length) {
        kind = c.clearing_on ? 2 : 0;
        scale = c.max_ray_length / len;
      }
    }
    ds[u] = d;
    scales[u] = scale;
    kinds[u] = kind;
    surface += kind == 1;
    clearing += kind == 2;
  }
  *n_surface += surface;
  *n_clearing += clearing;
}

#ifdef GS_INTEGRATOR_SSE2
// One image row of the pixel stage, two pixels per instruction. The arithmetic is the scalar
// path's, operation for operation (Eigen's R * p_C + o_W sums rows x and y left to right and
// row z as a0 + (a1 + a2)), so keys and fixed-point sums are bit-identical to it; the scalar
// path's conversions were most of the stage's time.
// The current run (same key) lives in registers during the row; `flush(key, run)` receives
// each finished run and `run_key`/`run` carry the open one across rows.
template <typename Flush>
void simdRow(const double* d, const double* scale, const std::uint8_t* kind, const double* x_of_u,
             int width, double y, const Eigen::Matrix3d& R, const Eigen::Vector3d& o_W,
             double inv_v, std::uint64_t* run_key, Accum* run, Flush&& flush) {
  std::uint64_t rk = *run_key;
  std::int64_t s0 = run->sum[0], s1 = run->sum[1], s2 = run->sum[2];
  std::uint32_t count = run->count;
  const __m128d vy = _mm_set1_pd(y), vinv = _mm_set1_pd(inv_v), vfix = _mm_set1_pd(kFixedScale);
  __m128d r[3][3], o[3];
  for (int a = 0; a < 3; ++a) {
    o[a] = _mm_set1_pd(o_W[a]);
    for (int b = 0; b < 3; ++b) r[a][b] = _mm_set1_pd(R(a, b));
  }
  for (int u = 0; u < width; u += 2) {
    if ((kind[u] | kind[u + 1]) == 0) continue;
    // (x d, y d, d) times the length scale, as the scalar path scales p_C (exact for scale 1).
    const __m128d vs = _mm_loadu_pd(scale + u), vd0 = _mm_loadu_pd(d + u);
    const __m128d px = _mm_mul_pd(_mm_mul_pd(_mm_loadu_pd(x_of_u + u), vd0), vs);
    const __m128d py = _mm_mul_pd(_mm_mul_pd(vy, vd0), vs);
    const __m128d vd = _mm_mul_pd(vd0, vs);
    __m128d w[3];
    for (int a = 0; a < 2; ++a) {
      w[a] = _mm_add_pd(_mm_add_pd(_mm_add_pd(_mm_mul_pd(r[a][0], px), _mm_mul_pd(r[a][1], py)),
                                   _mm_mul_pd(r[a][2], vd)),
                        o[a]);
    }
    w[2] = _mm_add_pd(_mm_add_pd(_mm_mul_pd(r[2][0], px),
                                 _mm_add_pd(_mm_mul_pd(r[2][1], py), _mm_mul_pd(r[2][2], vd))),
                      o[2]);
    alignas(16) std::int32_t idx[3][4];
    alignas(16) std::int64_t fixed[3][2];
    for (int a = 0; a < 3; ++a) {
      _mm_store_si128(reinterpret_cast<__m128i*>(idx[a]), floorToInt32(_mm_mul_pd(w[a], vinv)));
      _mm_store_si128(reinterpret_cast<__m128i*>(fixed[a]), truncToInt64(_mm_mul_pd(w[a], vfix)));
    }
    for (int lane = 0; lane < 2; ++lane) {
      const std::uint8_t k = kind[u + lane];
      if (k == 0 || u + lane >= width) continue;
      const std::uint64_t key =
          packKey(Index3(idx[0][lane], idx[1][lane], idx[2][lane])) | (k == 2 ? kClearingBit : 0);
      if (key != rk) {
        if (count != 0) {
          Accum a;
          a.sum[0] = s0;
          a.sum[1] = s1;
          a.sum[2] = s2;
          a.count = count;
          flush(rk, a);
        }
        rk = key;
        s0 = s1 = s2 = 0;
        count = 0;
      }
      s0 += fixed[0][lane];
      s1 += fixed[1][lane];
      s2 += fixed[2][lane];
      ++count;
    }
  }
  *run_key = rk;
  run->sum[0] = s0;
  run->sum[1] = s1;
  run->sum[2] = s2;
  run->count = count;
}
#endif

#ifdef GS_INTEGRATOR_AVX512
// simdRow() eight pixels per instruction, for CPUs with AVX-512 F/DQ (checked at run time):
// floor by round-down and a native double -> int64 truncation (the maskz forms only because
// GCC 12 warns about the undefined source of the plain ones). Contraction to FMA is off, so
// every lane does exactly the scalar path's operations.
template <typename Flush>
__attribute__((target("avx512f,avx512dq"), optimize("fp-contract=off"))) void simdRow512(
    const double* d, const double* scale, const std::uint8_t* kind, const double* x_of_u, int width,
    double y, const Eigen::Matrix3d& R, const Eigen::Vector3d& o_W, double inv_v,
    std::uint64_t* run_key, Accum* run, Flush&& flush) {
  std::uint64_t rk = *run_key;
  std::int64_t s0 = run->sum[0], s1 = run->sum[1], s2 = run->sum[2];
  std::uint32_t count = run->count;
  const __m512d vy = _mm512_set1_pd(y), vinv = _mm512_set1_pd(inv_v),
                vfix = _mm512_set1_pd(kFixedScale);
  __m512d r[3][3], o[3];
  for (int a = 0; a < 3; ++a) {
    o[a] = _mm512_set1_pd(o_W[a]);
    for (int b = 0; b < 3; ++b) r[a][b] = _mm512_set1_pd(R(a, b));
  }
  for (int u = 0; u < width; u += 8) {
    std::uint64_t kinds8;
    std::memcpy(&kinds8, kind + u, 8);
    if (kinds8 == 0) continue;
    const __m512d vs = _mm512_loadu_pd(scale + u), vd0 = _mm512_loadu_pd(d + u);
    const __m512d px = _mm512_mul_pd(_mm512_mul_pd(_mm512_loadu_pd(x_of_u + u), vd0), vs);
    const __m512d py = _mm512_mul_pd(_mm512_mul_pd(vy, vd0), vs);
    const __m512d vd = _mm512_mul_pd(vd0, vs);
    __m512d w[3];
    for (int a = 0; a < 2; ++a) {
      w[a] = _mm512_add_pd(
          _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(r[a][0], px), _mm512_mul_pd(r[a][1], py)),
                        _mm512_mul_pd(r[a][2], vd)),
          o[a]);
    }
    w[2] = _mm512_add_pd(
        _mm512_add_pd(_mm512_mul_pd(r[2][0], px),
                      _mm512_add_pd(_mm512_mul_pd(r[2][1], py), _mm512_mul_pd(r[2][2], vd))),
        o[2]);
    // Keys as packKey() builds them (index + offset as int64, masked, shifted), eight at once.
    __m512i key8 = _mm512_setzero_si512();
    alignas(64) std::int64_t fixed[3][8];
    for (int a = 0; a < 3; ++a) {
      const __m512d q = _mm512_maskz_roundscale_pd(0xFF, _mm512_mul_pd(w[a], vinv),
                                                   _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
      const __m512i i64 = _mm512_maskz_cvtepi32_epi64(0xFF, _mm512_maskz_cvttpd_epi32(0xFF, q));
      const __m512i part = _mm512_and_si512(_mm512_add_epi64(i64, _mm512_set1_epi64(kKeyOffset)),
                                            _mm512_set1_epi64(static_cast<std::int64_t>(kKeyMask)));
      key8 = _mm512_or_si512(key8,
                             _mm512_maskz_sll_epi64(0xFF, part, _mm_cvtsi32_si128(a * kKeyBits)));
      _mm512_store_si512(fixed[a], _mm512_maskz_cvttpd_epi64(0xFF, _mm512_mul_pd(w[a], vfix)));
    }
    const __m512i kinds64 =
        _mm512_maskz_cvtepu8_epi64(0xFF, _mm_cvtsi64_si128(static_cast<long long>(kinds8)));
    const __mmask8 clearing = _mm512_cmpeq_epi64_mask(kinds64, _mm512_set1_epi64(2));
    key8 = _mm512_mask_or_epi64(key8, clearing, key8,
                                _mm512_set1_epi64(static_cast<std::int64_t>(kClearingBit)));
    alignas(64) std::uint64_t keys[8];
    _mm512_store_si512(keys, key8);
    for (int lane = 0; lane < 8; ++lane) {
      const std::uint8_t k = kind[u + lane];
      if (k == 0 || u + lane >= width) continue;
      const std::uint64_t key = keys[lane];
      if (key != rk) {
        if (count != 0) {
          Accum a;
          a.sum[0] = s0;
          a.sum[1] = s1;
          a.sum[2] = s2;
          a.count = count;
          flush(rk, a);
        }
        rk = key;
        s0 = s1 = s2 = 0;
        count = 0;
      }
      s0 += fixed[0][lane];
      s1 += fixed[1][lane];
      s2 += fixed[2][lane];
      ++count;
    }
  }
  *run_key = rk;
  run->sum[0] = s0;
  run->sum[1] = s1;
  run->sum[2] = s2;
  run->count = count;
}
#endif

}  // namespace gs::mapping::detail
