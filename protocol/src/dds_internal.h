#pragma once
// Shared by the native (dds.cpp) and the ROS 2 (ros2_dds.cpp) transports: who wrote a sample.

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "gs/protocol/result.h"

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

// The plumbing every reader and writer shares (native and ROS 2), on their raw handles.
struct ReaderHandles {
  int32_t reader = 0, waitset = 0, condition = 0;
};
// Creates the reader (its matched writers go into `senders`) with a read condition on any
// sample state, attached to a waitset of `participant`. On error, what was made is left in
// `out` for closeReader().
std::optional<Error> openReader(dds_entity_t parent, dds_entity_t participant, dds_entity_t topic,
                                const dds_qos_t* qos, SenderCache* senders, const std::string& name,
                                ReaderHandles* out);
void closeReader(ReaderHandles* handles);  // the read condition goes with its reader
bool waitForData(int32_t waitset, std::chrono::milliseconds timeout);
uint32_t matchedWriters(int32_t reader);
uint32_t matchedReaders(int32_t writer);
bool waitForAcks(int32_t writer, std::chrono::milliseconds timeout);

}  // namespace detail
}  // namespace gs::protocol
