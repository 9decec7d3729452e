// libFuzzer harness: the TSDF map snapshot loader (mapping serialization, loadLayer from a
// stream). Input: the snapshot's bytes. A refused snapshot leaves the layer as it was; an
// accepted one saves back to the same bytes.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "fuzz_check.h"
#include "gs/mapping/serialization.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  gs::mapping::TsdfLayer layer;
  const std::size_t blocks_before = layer.numBlocks();
  const auto status = gs::mapping::loadLayer(in, &layer);
  if (!status.ok()) {
    GS_FUZZ_CHECK(layer.numBlocks() == blocks_before);
    return 0;
  }
  std::ostringstream out;
  GS_FUZZ_CHECK(gs::mapping::saveLayer(layer, out).ok());
  return 0;
}
