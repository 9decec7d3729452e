#include "gs/mapping/tsdf_layer.h"

#include "hash.h"

#include <algorithm>
#include <cmath>

namespace gs::mapping {

Status makePose(const Eigen::Vector3d& t_W_C, const Eigen::Quaterniond& q_W_C,
                Eigen::Isometry3d* T_W_C) {
  if (!t_W_C.allFinite()) return Status::error(ErrorCode::kBadPose, "pose: position is NaN/Inf");
  if (!q_W_C.coeffs().allFinite()) {
    return Status::error(ErrorCode::kBadPose, "pose: quaternion is NaN/Inf");
  }
  const double n = q_W_C.norm();
  if (std::abs(n - 1.0) > 1e-3) {
    return Status::error(ErrorCode::kBadPose,
                         "pose: quaternion is not unit (norm " + std::to_string(n) + ")");
  }
  T_W_C->setIdentity();
  T_W_C->linear() = q_W_C.normalized().toRotationMatrix();
  T_W_C->translation() = t_W_C;
  return Status::success();
}

TsdfLayer::TsdfLayer(const Config& config) : config_(config) {}

TsdfLayer TsdfLayer::clone() const {
  TsdfLayer copy(config_);
  copy.blocks_.reserve(blocks_.size());
  for (const auto& [index, block] : blocks_) {
    copy.blocks_.emplace(index, std::make_unique<TsdfBlock>(*block));
  }
  return copy;
}

GlobalVoxelIndex TsdfLayer::voxelIndexOf(const Eigen::Vector3d& p_W) const {
  const double inv = 1.0 / config_.voxel_size;
  return {static_cast<int>(std::floor(p_W.x() * inv)), static_cast<int>(std::floor(p_W.y() * inv)),
          static_cast<int>(std::floor(p_W.z() * inv))};
}

Eigen::Vector3d TsdfLayer::voxelCenter(const GlobalVoxelIndex& v) const {
  return (v.cast<double>().array() + 0.5).matrix() * config_.voxel_size;
}

const TsdfBlock* TsdfLayer::block(const BlockIndex& b) const {
  const auto it = blocks_.find(b);
  return it == blocks_.end() ? nullptr : it->second.get();
}

TsdfBlock* TsdfLayer::mutableBlock(const BlockIndex& b) {
  const auto it = blocks_.find(b);
  return it == blocks_.end() ? nullptr : it->second.get();
}

TsdfBlock& TsdfLayer::allocateBlock(const BlockIndex& b) {
  auto& slot = blocks_[b];
  if (!slot) slot = std::make_unique<TsdfBlock>();
  return *slot;
}

bool TsdfLayer::removeBlock(const BlockIndex& b) { return blocks_.erase(b) > 0; }

std::vector<BlockIndex> TsdfLayer::blockIndices() const {
  std::vector<BlockIndex> out;
  out.reserve(blocks_.size());
  for (const auto& entry : blocks_) out.push_back(entry.first);
  std::sort(out.begin(), out.end(), Index3Less());
  return out;
}

const TsdfVoxel* TsdfLayer::voxel(const GlobalVoxelIndex& v) const {
  const TsdfBlock* b = block(blockOf(v));
  if (b == nullptr) return nullptr;
  const Index3 l = localOf(v);
  return &b->at(l.x(), l.y(), l.z());
}

VoxelState TsdfLayer::state(const GlobalVoxelIndex& v) const {
  const TsdfVoxel* vox = voxel(v);
  return vox == nullptr ? VoxelState::kUnknown : stateOf(*vox);
}

std::uint64_t TsdfLayer::checksum() const {
  Fnv1a h;
  h.add(config_.voxel_size);
  h.add(config_.truncation_voxels);
  h.add(config_.max_weight);
  h.add(config_.w_th);
  h.addBytes(config_.bounds.min.data(), sizeof(double) * 3);
  h.addBytes(config_.bounds.max.data(), sizeof(double) * 3);
  for (const BlockIndex& b : blockIndices()) {
    h.addBytes(b.data(), sizeof(int) * 3);
    h.addBytes(blocks_.at(b)->voxels.data(), sizeof(TsdfVoxel) * kVoxelsPerBlock);
  }
  return h.value();
}

std::size_t TsdfLayer::memoryBytes() const {
  // Per entry: the block, the node (key, pointer, next) and a bucket pointer.
  const std::size_t per_entry = sizeof(TsdfBlock) + sizeof(BlockIndex) + 2 * sizeof(void*) + 8;
  return blocks_.size() * per_entry + blocks_.bucket_count() * sizeof(void*);
}

}  // namespace gs::mapping
