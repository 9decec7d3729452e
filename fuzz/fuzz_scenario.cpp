// libFuzzer harness: the scenario YAML loader (parseScenario, which loadScenario calls on the
// file's text, and its validateScenario). Input: the YAML text. Relative mesh paths resolve
// against a folder that does not exist, so nothing is read from disk.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.h"
#include "gs/protocol/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto scenario = gs::protocol::parseScenario(text, "/nonexistent-gs-fuzz");
  if (!scenario.ok()) {
    GS_FUZZ_CHECK(!scenario.error().reason.empty());
    return 0;
  }
  // parseScenario validated it; validating again must agree.
  GS_FUZZ_CHECK(!gs::protocol::validateScenario(*scenario));
  return 0;
}
