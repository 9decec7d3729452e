// libFuzzer harness: the TSDF map snapshot loader (mapping serialization, loadLayer from a
// stream). Input: one mode byte, then the snapshot's bytes. The snapshot ends in an FNV-1a
// checksum that random mutations almost never match, so with an odd mode byte the harness
// first rewrites the last 8 bytes to the checksum of the rest: the fuzzer then reaches the
// header and block decoding behind it; with an even one the bytes go in as they are. A refused
// snapshot leaves the layer as it was; an accepted one saves and loads again.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>

#include "fuzz_check.h"
#include "gs/mapping/serialization.h"

namespace {

std::uint64_t fnv1a(const char* p, std::size_t n) {
  std::uint64_t h = 1469598103934665603ULL;  // mapping/src/hash.h's offset basis
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  if ((data[0] & 1) != 0 && bytes.size() >= 8) {
    const std::uint64_t sum = fnv1a(bytes.data(), bytes.size() - 8);
    std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
  }
  std::istringstream in(bytes);
  gs::mapping::TsdfLayer layer;
  const std::size_t blocks_before = layer.numBlocks();
  const auto status = gs::mapping::loadLayer(in, &layer);
  if (!status.ok()) {
    GS_FUZZ_CHECK(layer.numBlocks() == blocks_before);
    return 0;
  }
  std::ostringstream out;
  GS_FUZZ_CHECK(gs::mapping::saveLayer(layer, out).ok());
  std::istringstream again(out.str());
  gs::mapping::TsdfLayer reloaded;
  GS_FUZZ_CHECK(gs::mapping::loadLayer(again, &reloaded).ok());
  GS_FUZZ_CHECK(reloaded.numBlocks() == layer.numBlocks());
  return 0;
}
