#include "gs/mapping/serialization.h"

#include "hash.h"

#include <octomap/OcTree.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

namespace gs::mapping {
namespace {

constexpr char kMagic[8] = {'G', 'S', 'T', 'S', 'D', 'F', '\0', '\0'};
constexpr std::uint32_t kHeaderSize = 8 + 4 + 4 + 8 + 4 + 4 + 4 + 48 + 8;

class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    putBytes(&v, sizeof(T));
  }
  void putBytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const char*>(p);
    buf_.insert(buf_.end(), c, c + n);
  }
  std::vector<char>& bytes() { return buf_; }
  void reserve(std::size_t n) { buf_.reserve(n); }

 private:
  std::vector<char> buf_;
};

class Reader {
 public:
  Reader(const char* p, std::size_t n) : p_(p), n_(n) {}
  template <typename T>
  bool get(T* v) {
    return getBytes(v, sizeof(T));
  }
  bool getBytes(void* dst, std::size_t n) {
    if (n > n_ - pos_) return false;
    std::memcpy(dst, p_ + pos_, n);
    pos_ += n;
    return true;
  }
  std::size_t remaining() const { return n_ - pos_; }

 private:
  const char* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
};

Status formatError(const std::string& what) {
  return Status::error(ErrorCode::kFormat, "layer file: " + what);
}

}  // namespace

std::vector<char> serializeLayer(const TsdfLayer& layer) {
  Writer w;
  const TsdfLayer::Config& c = layer.config();
  w.putBytes(kMagic, sizeof(kMagic));
  w.put(kLayerFormatVersion);
  w.put(kHeaderSize);
  w.put(c.voxel_size);
  w.put(static_cast<std::int32_t>(c.truncation_voxels));
  w.put(c.max_weight);
  w.put(c.w_th);
  w.putBytes(c.bounds.min.data(), 3 * sizeof(double));
  w.putBytes(c.bounds.max.data(), 3 * sizeof(double));
  const std::vector<BlockIndex> blocks = layer.blockIndices();
  // A block's voxels are (distance, weight) float pairs back to back, as the file stores them:
  // one copy per block (a checkpoint writes tens of MB while the map is read-locked).
  static_assert(sizeof(TsdfVoxel) == 2 * sizeof(float) && offsetof(TsdfVoxel, weight) == 4);
  w.reserve(w.bytes().size() + sizeof(std::uint64_t) +
            blocks.size() * (3 * sizeof(std::int32_t) + sizeof(TsdfBlock::voxels)) +
            sizeof(std::uint64_t));
  w.put(static_cast<std::uint64_t>(blocks.size()));
  for (const BlockIndex& b : blocks) {
    const std::int32_t idx[3] = {b.x(), b.y(), b.z()};
    w.putBytes(idx, sizeof(idx));
    const auto& voxels = layer.block(b)->voxels;
    w.putBytes(voxels.data(), sizeof(voxels));
  }
  Fnv1a h;
  h.addBytes(w.bytes().data(), w.bytes().size());
  w.put(h.value());
  return std::move(w.bytes());
}

Status saveLayer(const TsdfLayer& layer, std::ostream& out) {
  const std::vector<char> bytes = serializeLayer(layer);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) return Status::error(ErrorCode::kIo, "layer file: write failed");
  return Status::success();
}

Status saveLayer(const TsdfLayer& layer, const std::string& path) {
  std::ofstream f(path, std::ios::binary);
  if (!f) return Status::error(ErrorCode::kIo, "layer file: cannot open " + path);
  return saveLayer(layer, f);
}

Status loadLayer(std::istream& in, TsdfLayer* layer) {
  const std::vector<char> data((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
  if (data.size() < kHeaderSize + sizeof(std::uint64_t)) return formatError("truncated header");
  if (std::memcmp(data.data(), kMagic, sizeof(kMagic)) != 0) return formatError("bad magic");
  std::uint64_t stored;
  std::memcpy(&stored, data.data() + data.size() - sizeof(stored), sizeof(stored));
  Fnv1a h;
  h.addBytes(data.data(), data.size() - sizeof(stored));
  if (h.value() != stored) return formatError("checksum mismatch (corrupt or truncated)");

  Reader r(data.data() + sizeof(kMagic), data.size() - sizeof(kMagic) - sizeof(stored));
  std::uint32_t version = 0, header = 0;
  r.get(&version);
  r.get(&header);
  if (version != kLayerFormatVersion) {
    return formatError("unsupported version " + std::to_string(version));
  }
  if (header != kHeaderSize) return formatError("unexpected header size");
  TsdfLayer::Config c;
  std::int32_t trunc = 0;
  std::uint64_t count = 0;
  r.get(&c.voxel_size);
  r.get(&trunc);
  r.get(&c.max_weight);
  r.get(&c.w_th);
  r.getBytes(c.bounds.min.data(), 3 * sizeof(double));
  r.getBytes(c.bounds.max.data(), 3 * sizeof(double));
  r.get(&count);
  c.truncation_voxels = trunc;
  if (!(std::isfinite(c.voxel_size) && c.voxel_size > 0.0) || trunc < 1 || !(c.max_weight > 0.0f) ||
      !(c.w_th >= 0.0f)) {
    return formatError("invalid config values");
  }
  constexpr std::size_t kBlockBytes = 12 + kVoxelsPerBlock * 8;
  if (count > r.remaining() / kBlockBytes || count * kBlockBytes != r.remaining()) {
    return formatError("block count does not match file size");
  }
  TsdfLayer loaded(c);
  for (std::uint64_t i = 0; i < count; ++i) {
    std::int32_t idx[3];
    r.getBytes(idx, sizeof(idx));
    const BlockIndex b(idx[0], idx[1], idx[2]);
    if (loaded.block(b) != nullptr) return formatError("duplicate block");
    TsdfBlock& blk = loaded.allocateBlock(b);
    for (TsdfVoxel& v : blk.voxels) {
      r.get(&v.distance);
      r.get(&v.weight);
      if (!std::isfinite(v.distance) || !std::isfinite(v.weight) || v.weight < 0.0f) {
        return formatError("non-finite voxel");
      }
    }
  }
  *layer = std::move(loaded);
  return Status::success();
}

Status loadLayer(const std::string& path, TsdfLayer* layer) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Status::error(ErrorCode::kIo, "layer file: cannot open " + path);
  return loadLayer(f, layer);
}

Status exportOctomap(const TsdfLayer& layer, std::ostream& out) {
  octomap::OcTree tree(layer.voxelSize());
  layer.forEachBlock([&](const BlockIndex& b, const TsdfBlock& blk) {
    for (int z = 0; z < kBlockSide; ++z)
      for (int y = 0; y < kBlockSide; ++y)
        for (int x = 0; x < kBlockSide; ++x) {
          const VoxelState s = layer.stateOf(blk.at(x, y, z));
          if (s == VoxelState::kUnknown) continue;
          const Eigen::Vector3d c = layer.voxelCenter(TsdfLayer::globalOf(b, x, y, z));
          tree.updateNode(octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                           static_cast<float>(c.z())),
                          s == VoxelState::kOccupied, true);
        }
  });
  tree.updateInnerOccupancy();
  tree.prune();
  if (!tree.writeBinary(out)) return Status::error(ErrorCode::kIo, "octomap: write failed");
  return Status::success();
}

Status exportOctomap(const TsdfLayer& layer, const std::string& path) {
  std::ofstream f(path, std::ios::binary);
  if (!f) return Status::error(ErrorCode::kIo, "octomap: cannot open " + path);
  return exportOctomap(layer, f);
}

}  // namespace gs::mapping
