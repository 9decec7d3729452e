#pragma once
// Shared by the native (dds.cpp) and the ROS 2 (ros2_dds.cpp) transports: who wrote a sample.

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <thread>

namespace gs::protocol {

std::string participantGuidHex(const dds_builtintopic_guid_t& key);

// Polls predicate every 5 ms until it holds (true) or timeout passes (false).
bool waitUntil(std::chrono::milliseconds timeout, const auto& predicate) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!predicate()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

namespace detail {

// Publication handle -> participant GUID (hex), filled when a writer matches (a listener),
// so the sender of a sample stays known after its writer left.
struct SenderCache {
  std::mutex mutex;
  std::map<uint64_t, std::string> guids;

  std::string lookup(dds_entity_t reader, uint64_t publication_handle);
  static void onMatched(dds_entity_t reader, const dds_subscription_matched_status_t status,
                        void* arg);
};

}  // namespace detail
}  // namespace gs::protocol
