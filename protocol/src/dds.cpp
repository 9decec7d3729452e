#include "gs/protocol/dds.h"

#include <type_traits>

#include <dds/dds.h>

#include <map>
#include <thread>

#include "dds_internal.h"
#include "gs/protocol/fleet_keys.h"
#include "idl_convert.h"

namespace gs::protocol {
namespace {

Error ddsError(const std::string& what, dds_return_t rc) {
  return makeError("dds", what + " failed: " + dds_strretcode(rc));
}

// Cyclone allows one explicit dds_create_domain per id and process; participants created in
// this process share it, and the last one out deletes it.
struct DomainRegistry {
  std::mutex mutex;
  std::map<uint32_t, std::pair<dds_entity_t, int>> domains;  // id -> (handle, users)

  static DomainRegistry& get() {
    static DomainRegistry registry;
    return registry;
  }
};

enum class Durability { kVolatile, kTransientLocal };

struct QosSpec {
  Durability durability = Durability::kVolatile;
  int history_depth = 1;  // <= 0: keep all (bounded by kKeepAllSamples)
  bool liveliness = false;
  bool keyed = false;
};

// Resource limits on every reader and writer: nothing off the wire can make DDS queue without
// bound. Keep-all (frames) holds at most this many; a full reader back-pressures the writer.
constexpr int kKeepAllSamples = 64;
// Keyed topics hold one instance per UAV id (ValidationLimits::max_uav_id + 1).
constexpr int kMaxInstances = 256;

dds_qos_t* makeQos(const QosSpec& spec, const DdsConfig& config) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(config.write_blocking.count()));
  dds_qset_durability(qos, spec.durability == Durability::kTransientLocal
                               ? DDS_DURABILITY_TRANSIENT_LOCAL
                               : DDS_DURABILITY_VOLATILE);
  if (spec.history_depth <= 0) {
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    dds_qset_resource_limits(qos, kKeepAllSamples, spec.keyed ? kMaxInstances : 1, kKeepAllSamples);
  } else {
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, spec.history_depth);
    const int instances = spec.keyed ? kMaxInstances : 1;
    dds_qset_resource_limits(qos, instances * spec.history_depth, instances, spec.history_depth);
  }
  if (spec.liveliness) {
    dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(config.liveliness_lease.count()));
  }
  return qos;
}

template <typename Msg>
struct Traits;

#define GS_TRAITS(MSG, INDEX, KEYED, DURABILITY, DEPTH, LIVELINESS)                    \
  template <>                                                                          \
  struct Traits<MSG> {                                                                 \
    using Idl = gs_idl_##MSG;                                                          \
    static constexpr int kIndex = INDEX;                                               \
    static constexpr bool kKeyed = KEYED;                                              \
    static constexpr const char* kName = "gs_" #MSG;                                   \
    static const dds_topic_descriptor_t* descriptor() { return &gs_idl_##MSG##_desc; } \
    static QosSpec qos() { return {DURABILITY, DEPTH, LIVELINESS, KEYED}; }            \
  };

GS_TRAITS(UavHello, 0, true, Durability::kTransientLocal, 1, false)
GS_TRAITS(DepthFrame, 1, false, Durability::kVolatile, 0, false)
GS_TRAITS(UavState, 2, true, Durability::kVolatile, 16, true)
GS_TRAITS(PathAssignment, 3, true, Durability::kTransientLocal, 1, false)
GS_TRAITS(MissionState, 4, false, Durability::kTransientLocal, 1, false)
GS_TRAITS(ClockTick, 5, false, Durability::kTransientLocal, 1, false)
GS_TRAITS(StepDone, 6, true, Durability::kVolatile, 16, false)
#undef GS_TRAITS

template <typename Msg>
uint32_t keyOf(const typename Traits<Msg>::Idl& sample) {
  if constexpr (Traits<Msg>::kKeyed) {
    return sample.uav_id;
  } else {
    (void)sample;
    return 0;
  }
}

// The builtin security plugins (Debian installs them outside the loader's path) and the
// participant's files, as participant QoS properties (Cyclone's "dds.sec.*").
Result<dds_qos_t*> securityQos(const DdsConfig& config) {
  if (config.security_identity.empty()) {
    return makeError("security_identity", "a secure participant needs an identity");
  }
  auto files = securityFiles(config.security_dir, config.security_identity);
  if (!files) return files.error();
  dds_qos_t* qos = dds_create_qos();
  const std::string lib_dir = GS_DDS_SECURITY_LIB_DIR;
  auto plugin = [&](const char* kind, const char* lib, const char* init, const char* fini) {
    const std::string base = std::string("dds.sec.") + kind + ".library.";
    const std::string path = lib_dir.empty() ? lib : lib_dir + "/lib" + lib + ".so";
    dds_qset_prop(qos, (base + "path").c_str(), path.c_str());
    dds_qset_prop(qos, (base + "init").c_str(), init);
    dds_qset_prop(qos, (base + "finalize").c_str(), fini);
  };
  plugin("auth", "dds_security_auth", "init_authentication", "finalize_authentication");
  plugin("crypto", "dds_security_crypto", "init_crypto", "finalize_crypto");
  plugin("access", "dds_security_ac", "init_access_control", "finalize_access_control");
  auto file = [&](const char* name, const std::filesystem::path& path) {
    dds_qset_prop(qos, name, ("file:" + std::filesystem::absolute(path).string()).c_str());
  };
  file("dds.sec.auth.identity_ca", files->identity_ca);
  file("dds.sec.auth.identity_certificate", files->certificate);
  file("dds.sec.auth.private_key", files->private_key);
  file("dds.sec.access.permissions_ca", files->permissions_ca);
  file("dds.sec.access.governance", files->governance);
  file("dds.sec.access.permissions", files->permissions);
  return qos;
}

}  // namespace

template <typename Msg>
const char* topicName() {
  return Traits<Msg>::kName;
}

// ---------------------------------------------------------------- Participant

Result<std::shared_ptr<Participant>> Participant::create(const DdsConfig& config) {
  if (auto e = validateDdsConfig(config)) return *e;
  std::shared_ptr<Participant> p(new Participant(config));
  if (config.network != DdsNetwork::kEnvironment) {
    DomainRegistry& reg = DomainRegistry::get();
    std::lock_guard lock(reg.mutex);
    auto it = reg.domains.find(config.domain_id);
    if (it != reg.domains.end()) {
      ++it->second.second;
      p->owns_domain_ = true;
    } else {
      const std::string xml = cycloneConfigXml(config);
      const dds_entity_t domain = dds_create_domain(config.domain_id, xml.c_str());
      if (domain > 0) {
        reg.domains[config.domain_id] = {domain, 1};
        p->owns_domain_ = true;
      } else if (domain != DDS_RETCODE_PRECONDITION_NOT_MET) {
        // PRECONDITION_NOT_MET: the domain exists, created outside this wrapper: join it.
        return ddsError("dds_create_domain(" + std::to_string(config.domain_id) + ")", domain);
      }
    }
  }
  // From here on the destructor releases whatever was acquired.
  dds_qos_t* participant_qos = nullptr;
  if (!config.security_dir.empty()) {
    auto qos = securityQos(config);
    if (!qos) return qos.error();
    participant_qos = *qos;
  }
  p->participant_ = dds_create_participant(config.domain_id, participant_qos, nullptr);
  if (participant_qos) dds_delete_qos(participant_qos);
  if (p->participant_ < 0) {
    const dds_return_t rc = p->participant_;
    p->participant_ = 0;
    return ddsError("dds_create_participant", rc);
  }
  dds_qos_t* qos = nullptr;
  if (!config.partition.empty()) {
    qos = dds_create_qos();
    dds_qset_partition1(qos, config.partition.c_str());
  }
  p->publisher_ = dds_create_publisher(p->participant_, qos, nullptr);
  p->subscriber_ = dds_create_subscriber(p->participant_, qos, nullptr);
  if (qos) dds_delete_qos(qos);
  if (p->publisher_ < 0) return ddsError("dds_create_publisher", p->publisher_);
  if (p->subscriber_ < 0) return ddsError("dds_create_subscriber", p->subscriber_);
  return p;
}

Participant::~Participant() {
  if (participant_ > 0) dds_delete(participant_);  // deletes every child entity
  if (owns_domain_) {
    DomainRegistry& reg = DomainRegistry::get();
    std::lock_guard lock(reg.mutex);
    auto it = reg.domains.find(config_.domain_id);
    if (it != reg.domains.end() && --it->second.second == 0) {
      dds_delete(it->second.first);
      reg.domains.erase(it);
    }
  }
}

Result<int32_t> Participant::topic(int index, const void* descriptor, const char* name) {
  std::lock_guard lock(topics_mutex_);
  if (topics_[index] > 0) return topics_[index];
  const dds_entity_t t = dds_create_topic(
      participant_, static_cast<const dds_topic_descriptor_t*>(descriptor), name, nullptr, nullptr);
  if (t < 0) return ddsError(std::string("dds_create_topic(") + name + ")", t);
  topics_[index] = t;
  return t;
}

// ---------------------------------------------------------------- Writer

template <typename Msg>
Result<Writer<Msg>> Writer<Msg>::create(std::shared_ptr<Participant> participant) {
  if (!participant) return makeError("dds", "null participant");
  using T = Traits<Msg>;
  auto topic = participant->topic(T::kIndex, T::descriptor(), T::kName);
  if (!topic) return topic.error();
  dds_qos_t* qos = makeQos(T::qos(), participant->config());
  const dds_entity_t w = dds_create_writer(participant->publisher(), *topic, qos, nullptr);
  dds_delete_qos(qos);
  if (w < 0) return ddsError(std::string("dds_create_writer(") + T::kName + ")", w);
  Writer writer;
  writer.participant_ = std::move(participant);
  writer.writer_ = w;
  return writer;
}

template <typename Msg>
Writer<Msg>::Writer(Writer&& other) noexcept
    : participant_(std::move(other.participant_)), writer_(other.writer_) {
  other.writer_ = 0;
}

template <typename Msg>
Writer<Msg>& Writer<Msg>::operator=(Writer&& other) noexcept {
  if (this != &other) {
    if (writer_ > 0) dds_delete(writer_);
    participant_ = std::move(other.participant_);
    writer_ = other.writer_;
    other.writer_ = 0;
  }
  return *this;
}

template <typename Msg>
Writer<Msg>::~Writer() {
  if (writer_ > 0) dds_delete(writer_);
}

template <typename Msg>
Status Writer<Msg>::write(const Msg& message) {
  if (writer_ <= 0) return makeError("dds", "writer not open");
  if (auto e = validate(message, participant_->config().limits)) return e;
  idl::Encoded<Msg> encoded;
  idl::encode(message, encoded);
  const dds_return_t rc = dds_write(writer_, &encoded.sample);
  if (rc < 0) return ddsError(std::string("dds_write(") + Traits<Msg>::kName + ")", rc);
  return std::nullopt;
}

template <typename Msg>
Status Writer<Msg>::unregister(uint32_t uav_id) {
  if constexpr (!Traits<Msg>::kKeyed) {
    (void)uav_id;
    return makeError("dds", std::string(Traits<Msg>::kName) + " is not keyed by UAV");
  } else {
    if (writer_ <= 0) return makeError("dds", "writer not open");
    typename Traits<Msg>::Idl sample{};
    sample.uav_id = uav_id;
    const dds_return_t rc = dds_unregister_instance(writer_, &sample);
    if (rc < 0) return ddsError("dds_unregister_instance", rc);
    return std::nullopt;
  }
}

template <typename Msg>
uint32_t Writer<Msg>::matchedReaders() const {
  return detail::matchedReaders(writer_);
}

template <typename Msg>
bool Writer<Msg>::waitForReaders(uint32_t count, std::chrono::milliseconds timeout) const {
  return waitUntil(timeout, [&] { return matchedReaders() >= count; });
}

template <typename Msg>
bool Writer<Msg>::waitForAcks(std::chrono::milliseconds timeout) const {
  return detail::waitForAcks(writer_, timeout);
}

// ---------------------------------------------------------------- Reader

std::string participantGuidHex(const dds_builtintopic_guid_t& key) {
  static const char* kHex = "0123456789abcdef";
  std::string guid;
  for (uint8_t b : key.v) {
    guid.push_back(kHex[b >> 4]);
    guid.push_back(kHex[b & 15]);
  }
  return guid;
}

std::string detail::SenderCache::lookup(dds_entity_t reader, uint64_t publication_handle) {
  {
    std::lock_guard lock(mutex);
    if (auto it = guids.find(publication_handle); it != guids.end()) return it->second;
  }
  dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, publication_handle);
  if (!ep) return "";
  std::string guid = participantGuidHex(ep->participant_key);
  dds_builtintopic_free_endpoint(ep);
  std::lock_guard lock(mutex);
  guids[publication_handle] = guid;  // only known writers are cached
  return guid;
}

void detail::SenderCache::onMatched(dds_entity_t reader,
                                    const dds_subscription_matched_status_t status, void* arg) {
  if (status.current_count_change > 0) {
    static_cast<SenderCache*>(arg)->lookup(reader, status.last_publication_handle);
  }
}

std::optional<Error> detail::openReader(dds_entity_t parent, dds_entity_t participant,
                                        dds_entity_t topic, const dds_qos_t* qos,
                                        SenderCache* senders, const std::string& name,
                                        ReaderHandles* out) {
  dds_listener_t* listener = dds_create_listener(senders);
  dds_lset_subscription_matched(listener, &SenderCache::onMatched);
  const dds_entity_t reader = dds_create_reader(parent, topic, qos, listener);
  dds_delete_listener(listener);
  if (reader < 0) return ddsError("dds_create_reader(" + name + ")", reader);
  out->reader = reader;
  out->condition = dds_create_readcondition(reader, DDS_ANY_STATE);
  if (out->condition < 0) return ddsError("dds_create_readcondition", out->condition);
  out->waitset = dds_create_waitset(participant);
  if (out->waitset < 0) return ddsError("dds_create_waitset", out->waitset);
  const dds_return_t rc = dds_waitset_attach(out->waitset, out->condition, 0);
  if (rc < 0) return ddsError("dds_waitset_attach", rc);
  return std::nullopt;
}

void detail::closeReader(ReaderHandles* h) {
  if (h->waitset > 0) dds_delete(h->waitset);
  if (h->reader > 0) dds_delete(h->reader);
  *h = {};
}

bool detail::waitForData(int32_t waitset, std::chrono::milliseconds timeout) {
  if (waitset <= 0) return false;
  return dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(timeout.count())) > 0;
}

uint32_t detail::matchedWriters(int32_t reader) {
  dds_subscription_matched_status_t st{};
  if (reader <= 0 || dds_get_subscription_matched_status(reader, &st) < 0) return 0;
  return st.current_count;
}

uint32_t detail::matchedReaders(int32_t writer) {
  dds_publication_matched_status_t st{};
  if (writer <= 0 || dds_get_publication_matched_status(writer, &st) < 0) return 0;
  return st.current_count;
}

bool detail::waitForAcks(int32_t writer, std::chrono::milliseconds timeout) {
  if (writer <= 0) return false;
  return dds_wait_for_acks(writer, DDS_MSECS(timeout.count())) == DDS_RETCODE_OK;
}

template <typename Msg>
Result<Reader<Msg>> Reader<Msg>::create(std::shared_ptr<Participant> participant) {
  if (!participant) return makeError("dds", "null participant");
  using T = Traits<Msg>;
  auto topic = participant->topic(T::kIndex, T::descriptor(), T::kName);
  if (!topic) return topic.error();
  Reader reader;
  reader.participant_ = participant;
  reader.senders_ = std::make_shared<detail::SenderCache>();
  dds_qos_t* qos = makeQos(T::qos(), participant->config());
  detail::ReaderHandles h;
  auto e = detail::openReader(participant->subscriber(), participant->handle(), *topic, qos,
                              reader.senders_.get(), T::kName, &h);
  dds_delete_qos(qos);
  reader.reader_ = h.reader;
  reader.waitset_ = h.waitset;
  reader.condition_ = h.condition;
  if (e) return *e;  // the destructor closes what was made
  return reader;
}

template <typename Msg>
Reader<Msg>::Reader(Reader&& other) noexcept
    : participant_(std::move(other.participant_)),
      senders_(std::move(other.senders_)),
      reader_(other.reader_),
      waitset_(other.waitset_),
      condition_(other.condition_) {
  other.reader_ = other.waitset_ = other.condition_ = 0;
}

template <typename Msg>
Reader<Msg>& Reader<Msg>::operator=(Reader&& other) noexcept {
  if (this != &other) {
    close();
    participant_ = std::move(other.participant_);
    senders_ = std::move(other.senders_);
    reader_ = other.reader_;
    waitset_ = other.waitset_;
    condition_ = other.condition_;
    other.reader_ = other.waitset_ = other.condition_ = 0;
  }
  return *this;
}

template <typename Msg>
void Reader<Msg>::close() {
  detail::ReaderHandles h{reader_, waitset_, condition_};
  detail::closeReader(&h);
  reader_ = waitset_ = condition_ = 0;
}

template <typename Msg>
Reader<Msg>::~Reader() {
  close();
}

template <typename Msg>
Batch<Msg> Reader<Msg>::take(size_t max_samples) {
  using Idl = typename Traits<Msg>::Idl;
  Batch<Msg> batch;
  if (reader_ <= 0 || max_samples == 0) return batch;
  std::vector<void*> samples(max_samples, nullptr);  // null first pointer: DDS lends memory
  std::vector<dds_sample_info_t> infos(max_samples);
  const dds_return_t n = dds_take(reader_, samples.data(), infos.data(), max_samples,
                                  static_cast<uint32_t>(max_samples));
  if (n < 0) {
    batch.rejected.push_back(ddsError("dds_take", n));
    return batch;
  }
  const ValidationLimits& limits = participant_->config().limits;
  for (dds_return_t i = 0; i < n; ++i) {
    const Idl& sample = *static_cast<const Idl*>(samples[i]);
    if (!infos[i].valid_data) {
      // Invalid samples carry only the key: they announce an instance state change.
      if (Traits<Msg>::kKeyed && infos[i].instance_state != DDS_IST_ALIVE) {
        batch.gone.push_back(keyOf<Msg>(sample));
      }
      continue;
    }
    // Rejects name the sender, so a log line says which UAV sent what.
    auto fromSender = [&sample](Error e) {
      if constexpr (requires { sample.uav_id; }) {
        e.reason = "from UAV " + std::to_string(sample.uav_id) + ": " + e.reason;
      }
      return e;
    };
    if constexpr (std::is_same_v<Msg, DepthFrame>) {
      // Checked before the image is copied out of DDS (issue 23): its size against the limits
      // and its own length, then the station's precheck.
      FrameHeader h{sample.uav_id,
                    sample.seq,
                    sample.width,
                    sample.height,
                    sample.depth_mm._length,
                    senderOf(infos[i].publication_handle)};
      Status e = validateImageSize(h.width, h.height, "image", limits);
      if (!e && h.samples != uint64_t{h.width} * h.height) {
        e = makeError("image.depth_mm", std::to_string(h.samples) +
                                            " samples, expected width*height = " +
                                            std::to_string(uint64_t{h.width} * h.height));
      }
      if (!e && precheck_) e = precheck_(h);
      if (e) {
        batch.rejected.push_back(fromSender(*e));
        continue;
      }
    }
    Result<Msg> decoded = idl::decode(sample);
    if (!decoded) {
      batch.rejected.push_back(fromSender(decoded.error()));
      continue;
    }
    if (auto e = validate(*decoded, limits)) {
      batch.rejected.push_back(fromSender(*e));
      continue;
    }
    batch.messages.push_back(std::move(decoded).value());
    batch.senders.push_back(senderOf(infos[i].publication_handle));
  }
  dds_return_loan(reader_, samples.data(), n);
  return batch;
}

template <typename Msg>
std::string Reader<Msg>::senderOf(uint64_t publication_handle) {
  return senders_ ? senders_->lookup(reader_, publication_handle) : "";
}

template <typename Msg>
bool Reader<Msg>::waitForData(std::chrono::milliseconds timeout) {
  return detail::waitForData(waitset_, timeout);
}

template <typename Msg>
uint32_t Reader<Msg>::matchedWriters() const {
  return detail::matchedWriters(reader_);
}

template <typename Msg>
bool Reader<Msg>::waitForWriters(uint32_t count, std::chrono::milliseconds timeout) const {
  return waitUntil(timeout, [&] { return matchedWriters() >= count; });
}

// ---------------------------------------------------------------- WaitSet

Result<WaitSet> WaitSet::create(std::shared_ptr<Participant> participant) {
  if (!participant) return makeError("dds", "null participant");
  WaitSet w;
  w.participant_ = std::move(participant);
  w.waitset_ = dds_create_waitset(w.participant_->handle());
  if (w.waitset_ < 0) {
    const dds_return_t rc = w.waitset_;
    w.waitset_ = 0;
    return ddsError("dds_create_waitset", rc);
  }
  return w;
}

WaitSet::WaitSet(WaitSet&& other) noexcept
    : participant_(std::move(other.participant_)), waitset_(other.waitset_) {
  other.waitset_ = 0;
}

WaitSet& WaitSet::operator=(WaitSet&& other) noexcept {
  if (this != &other) {
    if (waitset_ > 0) dds_delete(waitset_);
    participant_ = std::move(other.participant_);
    waitset_ = other.waitset_;
    other.waitset_ = 0;
  }
  return *this;
}

WaitSet::~WaitSet() {
  if (waitset_ > 0) dds_delete(waitset_);
}

Status WaitSet::attachCondition(int32_t condition) {
  if (waitset_ <= 0 || condition <= 0) return makeError("dds", "waitset or reader not open");
  const dds_return_t rc = dds_waitset_attach(waitset_, condition, 0);
  if (rc < 0) return ddsError("dds_waitset_attach", rc);
  return std::nullopt;
}

bool WaitSet::wait(std::chrono::milliseconds timeout) {
  return detail::waitForData(waitset_, timeout);
}

#define GS_INSTANTIATE(MSG)              \
  template const char* topicName<MSG>(); \
  template class Writer<MSG>;            \
  template class Reader<MSG>;

GS_INSTANTIATE(UavHello)
GS_INSTANTIATE(DepthFrame)
GS_INSTANTIATE(UavState)
GS_INSTANTIATE(PathAssignment)
GS_INSTANTIATE(MissionState)
GS_INSTANTIATE(ClockTick)
GS_INSTANTIATE(StepDone)
#undef GS_INSTANTIATE

}  // namespace gs::protocol
