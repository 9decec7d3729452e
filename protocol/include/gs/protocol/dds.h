#pragma once
// Thin Cyclone DDS transport for the protocol messages. No DDS or generated IDL header leaks
// from here: entities are plain int32 handles owned by these RAII classes.
//
// Network: by default every participant is loopback-only (127.0.0.1, no multicast, unicast
// discovery over ParticipantIndex ports), so tests and single-host missions never see other
// hosts' traffic. Set DdsConfig::network = DdsNetwork::kLan (optionally naming the interface
// and unicast peers) for UAVs on other hosts, or kEnvironment to use $CYCLONEDDS_URI as is.
// A unique DdsConfig::partition (e.g. per mission run) isolates runs sharing a domain.
//
// Every write validates first; every take decodes + validates and reports rejects as Errors.
// Nothing here throws. Threads: a Writer may be shared (dds_write is thread-safe); use each
// Reader from one thread at a time (take() lends the reader's buffer until it returns).

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "gs/protocol/messages.h"
#include "gs/protocol/result.h"
#include "gs/protocol/validation.h"

namespace gs::protocol {

enum class DdsNetwork {
  kLoopback,    // 127.0.0.1 only, multicast off, unicast peer 127.0.0.1 (default)
  kLan,         // a real network: multicast discovery (plus optional unicast peers)
  kEnvironment  // whatever $CYCLONEDDS_URI (or Cyclone's defaults) says
};

struct DdsConfig {
  uint32_t domain_id = 0;  // 0..230 (Cyclone's port mapping limit)
  DdsNetwork network = DdsNetwork::kLoopback;
  std::string partition;           // empty = default partition
  std::string network_interface;   // kLan: interface name or address; empty = auto
  std::vector<std::string> peers;  // kLan: extra unicast peers (addresses or hosts)
  bool lan_multicast = true;       // kLan: multicast discovery
  uint32_t max_participants = 16;  // loopback: ParticipantIndex ports probed per host
  std::chrono::milliseconds liveliness_lease{3000};  // UavState writers
  std::chrono::milliseconds write_blocking{2000};    // reliable writer back-pressure limit
  // Largest serialized sample DDS accepts, either way (Cyclone's Internal/MaxSampleSize);
  // 0 = a frame of limits.max_image_pixels plus its header. Bigger samples are dropped by DDS
  // before the station sees them.
  uint64_t max_sample_bytes = 0;
  ValidationLimits limits;
  // DDS Security (issue 23, gs/protocol/fleet_keys.h): the fleet's key directory and which of
  // its identities this participant is ("station", "uav<k>"); empty dir = no security. A
  // secure participant talks only to participants authenticated by the same identity CA.
  std::string security_dir;
  std::string security_identity;
};

// Highest domain id Cyclone's default port mapping allows.
inline constexpr uint32_t kMaxDomainId = 230;

// The Cyclone DDS XML configuration this config means (empty for kEnvironment). Usable as
// CYCLONEDDS_URI content by other tools.
std::string cycloneConfigXml(const DdsConfig& config);
// Rejects domain ids beyond kMaxDomainId and interface/peer strings that are not plain
// host names or addresses (they are pasted into the XML).
Status validateDdsConfig(const DdsConfig& config);

// For command-line flags (e.g. --dds-network): "loopback", "lan", "env".
Result<DdsNetwork> ddsNetworkFromString(const std::string& name);
const char* toString(DdsNetwork network);

// A domain id in [1, kMaxDomainId] derived from the process id, so that parallel test runs
// on one host rarely share a domain (combine with a partition for a guarantee).
uint32_t domainIdFromPid();

// Topic names, as seen by other DDS tools.
template <typename Msg>
const char* topicName();

class Participant {
 public:
  static Result<std::shared_ptr<Participant>> create(const DdsConfig& config);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  const DdsConfig& config() const { return config_; }
  int32_t handle() const { return participant_; }
  int32_t publisher() const { return publisher_; }
  int32_t subscriber() const { return subscriber_; }

 private:
  template <typename>
  friend class Writer;
  template <typename>
  friend class Reader;
  // Topic handle, created on first use (index is the message's slot in topics_).
  Result<int32_t> topic(int index, const void* descriptor, const char* name);

  Participant(const DdsConfig& config) : config_(config) {}
  DdsConfig config_;
  int32_t participant_ = 0;
  int32_t publisher_ = 0;
  int32_t subscriber_ = 0;
  std::mutex topics_mutex_;
  int32_t topics_[8] = {};
  bool owns_domain_ = false;
};

// QoS per topic (fixed by the protocol so both ends match):
//   UavHello        reliable, transient-local, keep-last 1 per UAV
//   DepthFrame      reliable, keep-all up to 64 (writer blocks up to write_blocking when readers
//   lag) UavState        reliable, keep-last 4 per UAV, automatic liveliness with liveliness_lease
//   PathAssignment  reliable, transient-local, keep-last 1 per UAV
//   MissionState    reliable, transient-local, keep-last 1
//   ClockTick       reliable, transient-local, keep-last 1
//   StepDone        reliable, keep-last 1 per UAV
template <typename Msg>
class Writer {
 public:
  static Result<Writer> create(std::shared_ptr<Participant> participant);
  Writer(Writer&& other) noexcept;
  Writer& operator=(Writer&& other) noexcept;
  ~Writer();

  // Validates with the participant's limits, then publishes.
  Status write(const Msg& message);
  // Keyed topics: tells readers this UAV's instance is gone (NOT_ALIVE) without data.
  Status unregister(uint32_t uav_id);
  uint32_t matchedReaders() const;
  bool waitForReaders(uint32_t count, std::chrono::milliseconds timeout) const;
  // Reliable delivery to every matched reader acknowledged.
  bool waitForAcks(std::chrono::milliseconds timeout) const;

 private:
  Writer() = default;
  std::shared_ptr<Participant> participant_;
  int32_t writer_ = 0;
};

template <typename Msg>
struct Batch {
  std::vector<Msg> messages;  // decoded and validated, in arrival order
  // Per message: the DDS participant that wrote it (GUID prefix, hex). The station binds a
  // UAV id to the participant of its hello, so another process cannot speak for it.
  std::vector<std::string> senders;
  std::vector<Error> rejected;  // samples that failed decoding or validation
  std::vector<uint32_t> gone;   // keyed topics: UAVs whose writer left or lost liveliness
  bool empty() const { return messages.empty() && rejected.empty() && gone.empty(); }
};

// What a DepthFrame sample says about itself, read before its image is copied out of DDS: the
// size is checked against ValidationLimits and the sample's own length, then the reader's
// precheck (the station: is the id registered, held by this sender, is this its camera?).
struct FrameHeader {
  uint32_t uav_id = 0;
  uint64_t seq = 0;
  uint32_t width = 0, height = 0;
  uint64_t samples = 0;  // elements in depth_mm
  std::string sender;    // participant GUID (Batch::senders)
};
using FramePrecheck = std::function<Status(const FrameHeader&)>;

namespace detail {
struct SenderCache;  // dds_internal.h
}

template <typename Msg>
class Reader {
 public:
  static Result<Reader> create(std::shared_ptr<Participant> participant);
  Reader(Reader&& other) noexcept;
  Reader& operator=(Reader&& other) noexcept;
  ~Reader();

  // Takes up to max_samples pending samples (DDS loans are returned before this returns).
  Batch<Msg> take(size_t max_samples = 64);
  // DepthFrame readers: refuse frames by their header, before the image is copied.
  void setFramePrecheck(FramePrecheck precheck) { precheck_ = std::move(precheck); }
  // True when a sample (or an instance state change) is pending; false on timeout.
  bool waitForData(std::chrono::milliseconds timeout);
  uint32_t matchedWriters() const;
  bool waitForWriters(uint32_t count, std::chrono::milliseconds timeout) const;
  // Its read condition (any sample or instance change), for a WaitSet over several readers.
  int32_t readCondition() const { return condition_; }

 private:
  Reader() = default;
  void close();
  std::string senderOf(uint64_t publication_handle);
  std::shared_ptr<Participant> participant_;
  std::shared_ptr<detail::SenderCache> senders_;  // who wrote each sample (participant GUID)
  FramePrecheck precheck_;
  int32_t reader_ = 0;
  int32_t waitset_ = 0;
  int32_t condition_ = 0;
};

// Waits on several readers at once: a thread that serves many topics wakes as soon as any of
// them has data, rather than polling one of them with a timeout.
class WaitSet {
 public:
  static Result<WaitSet> create(std::shared_ptr<Participant> participant);
  WaitSet(WaitSet&& other) noexcept;
  WaitSet& operator=(WaitSet&& other) noexcept;
  ~WaitSet();

  // Any reader with a readCondition(): Reader<Msg>, ros2::Ros2Reader<Msg>.
  template <typename AnyReader>
  Status attach(const AnyReader& reader) {
    return attachCondition(reader.readCondition());
  }
  // True when an attached reader has data (or an instance changed); false on timeout.
  bool wait(std::chrono::milliseconds timeout);

 private:
  WaitSet() = default;
  Status attachCondition(int32_t condition);
  std::shared_ptr<Participant> participant_;
  int32_t waitset_ = 0;
};

}  // namespace gs::protocol
