// Versioned, checksummed binary snapshot of a whole TsdfLayer (config + every block), and the
// OctoMap (.bt) export of its known voxels.
//
// Layout (little endian): "GSTSDF\0\0" magic, u32 format version, u32 header size, config
// (voxel size f64, truncation voxels i32, max weight f32, W_th f32, bounds 6×f64), u64 block
// count, then per block (sorted) 3×i32 index + 512×(f32 distance, f32 weight); finally the
// u64 FNV-1a checksum of every byte before it.
#pragma once

#include "gs/mapping/tsdf_layer.h"
#include "gs/mapping/types.h"

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace gs::mapping {

inline constexpr std::uint32_t kLayerFormatVersion = 1;

// The file's bytes, in memory (what saveLayer writes).
std::vector<char> serializeLayer(const TsdfLayer& layer);
Status saveLayer(const TsdfLayer& layer, std::ostream& out);
Status saveLayer(const TsdfLayer& layer, const std::string& path);

// On success *layer is replaced (config included); on any error it is left untouched.
Status loadLayer(std::istream& in, TsdfLayer* layer);
Status loadLayer(const std::string& path, TsdfLayer* layer);

// OctoMap binary tree at the layer's resolution: occupied voxels as occupied, empty as free,
// unknown left out. Needs liboctomap (linked privately; no OctoMap types in this header).
Status exportOctomap(const TsdfLayer& layer, std::ostream& out);
Status exportOctomap(const TsdfLayer& layer, const std::string& path);

}  // namespace gs::mapping
