// Private helpers of the TSDF integrator: a flat hash map, a select-based voxel traversal and
// SSE2 conversions. Kept apart so tsdf_integrator.cc stays readable.
#pragma once

#include "gs/mapping/types.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#define GS_INTEGRATOR_SSE2 1
#endif

namespace gs::mapping::detail {

// Open-addressing hash map from 64-bit keys (linear probing, power-of-two capacity): the
// per-pixel bundling and the per-block ray lists did a node allocation and a pointer chase per
// std::unordered_map access, a large share of the pixel stage.
template <typename V>
class FlatMap {
 public:
  FlatMap() { rehash(1024); }
  V& operator[](std::uint64_t key) {
    if (2 * (size_ + 1) > keys_.size()) rehash(2 * keys_.size());
    std::size_t i = slot(key);
    if (!used_[i]) {
      used_[i] = 1;
      keys_[i] = key;
      ++size_;
    }
    return values_[i];
  }
  std::size_t size() const { return size_; }
  template <typename F>  // F(key, value&), in slot order (callers sort where order matters)
  void forEach(F&& f) {
    for (std::size_t i = 0; i < keys_.size(); ++i)
      if (used_[i]) f(keys_[i], values_[i]);
  }

 private:
  std::size_t slot(std::uint64_t key) const {
    const std::size_t mask = keys_.size() - 1;
    // Packed keys keep z in the high bits: mix every bit into the low ones (murmur3 finalizer).
    std::uint64_t h = (key ^ (key >> 33)) * 0xFF51AFD7ED558CCDull;
    h = (h ^ (h >> 33)) * 0xC4CEB9FE1A85EC53ull;
    std::size_t i = static_cast<std::size_t>(h ^ (h >> 33)) & mask;
    while (used_[i] && keys_[i] != key) i = (i + 1) & mask;
    return i;
  }
  void rehash(std::size_t capacity) {
    std::vector<std::uint64_t> keys(capacity);
    std::vector<V> values(capacity);
    std::vector<std::uint8_t> used(capacity, 0);
    keys.swap(keys_);
    values.swap(values_);
    used.swap(used_);
    size_ = 0;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (used[i]) (*this)[keys[i]] = std::move(values[i]);
    }
  }
  std::vector<std::uint64_t> keys_;
  std::vector<V> values_;
  std::vector<std::uint8_t> used_;
  std::size_t size_ = 0;
};

// traverseGrid() from a to b at `cell` (same arithmetic, so the same voxels in the same
// order), calling visit(ix, iy, iz) per voxel. The axis choice and step are selects instead of
// an indexed, mispredicted branch: the traversal was a fifth of the voxel-update stage.
template <typename Visit>
inline void traverseVoxels(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double cell,
                           Visit&& visit) {
  const Eigen::Vector3d d = b - a;
  const double length = d.norm();
  const double inv_cell = 1.0 / cell;
  int ix = static_cast<int>(std::floor(a.x() * inv_cell));
  int iy = static_cast<int>(std::floor(a.y() * inv_cell));
  int iz = static_cast<int>(std::floor(a.z() * inv_cell));
  if (!(length > 0.0)) {
    visit(ix, iy, iz);
    return;
  }
  const Eigen::Vector3d dir = d / length;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int step[3];
  double t_max[3], t_delta[3];
  const int idx0[3] = {ix, iy, iz};
  for (int i = 0; i < 3; ++i) {
    if (dir[i] > 0.0) {
      step[i] = 1;
      t_delta[i] = cell / dir[i];
      t_max[i] = ((idx0[i] + 1) * cell - a[i]) / dir[i];
    } else if (dir[i] < 0.0) {
      step[i] = -1;
      t_delta[i] = -cell / dir[i];
      t_max[i] = (idx0[i] * cell - a[i]) / dir[i];
    } else {
      step[i] = 0;
      t_delta[i] = kInf;
      t_max[i] = kInf;
    }
  }
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  while (true) {
    visit(ix, iy, iz);
    const bool y_first = ty < tx;
    const double m01 = y_first ? ty : tx;
    const bool z_first = tz < m01;
    const double m = z_first ? tz : m01;
    if (m >= length) return;
    const bool sx = !z_first && !y_first, sy = !z_first && y_first;
    ix += sx ? step[0] : 0;
    iy += sy ? step[1] : 0;
    iz += z_first ? step[2] : 0;
    tx = sx ? tx + t_delta[0] : tx;
    ty = sy ? ty + t_delta[1] : ty;
    tz = z_first ? tz + t_delta[2] : tz;
  }
}

#ifdef GS_INTEGRATOR_SSE2
// trunc(y) as int64 for |y| < 2^51, two lanes: round to nearest with the 1.5·2^52 shifter,
// step back towards zero where that rounded away, and read the integer from the mantissa.
inline __m128i truncToInt64(__m128d y) {
  const __m128d shifter = _mm_set1_pd(6755399441055744.0);
  const __m128d one = _mm_set1_pd(1.0), zero = _mm_setzero_pd();
  __m128d r = _mm_sub_pd(_mm_add_pd(y, shifter), shifter);
  const __m128d up = _mm_and_pd(_mm_cmpgt_pd(r, y), _mm_cmpge_pd(y, zero));
  const __m128d down = _mm_and_pd(_mm_cmplt_pd(r, y), _mm_cmplt_pd(y, zero));
  r = _mm_add_pd(_mm_sub_pd(r, _mm_and_pd(up, one)), _mm_and_pd(down, one));
  return _mm_sub_epi64(_mm_castpd_si128(_mm_add_pd(r, shifter)), _mm_castpd_si128(shifter));
}

// floor() to int32 of two lanes, as fastFloor().
inline __m128i floorToInt32(__m128d q) {
  const __m128i t = _mm_cvttpd_epi32(q);
  const __m128d back = _mm_cvtepi32_pd(t);
  // -1 where q < trunc(q): the mask's low 32 bits of each lane, packed like t.
  const __m128i lt = _mm_castpd_si128(_mm_cmplt_pd(q, back));
  return _mm_add_epi32(t, _mm_shuffle_epi32(lt, _MM_SHUFFLE(3, 3, 2, 0)));
}
#endif

}  // namespace gs::mapping::detail
