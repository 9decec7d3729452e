#include "gs/protocol/ros2/dds.h"

#include <dds/dds.h>

#include <cctype>

#include "dds_internal.h"
#include "ros2_idl_convert.h"

namespace gs::protocol::ros2 {
namespace {

Error ddsError(const std::string& what, dds_return_t rc) {
  return makeError("dds", what + " failed: " + dds_strretcode(rc));
}

dds_qos_t* makeQos(const Ros2Qos& spec, const DdsConfig& config) {
  dds_qos_t* qos = dds_create_qos();
  if (spec.reliable) {
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(config.write_blocking.count()));
  } else {
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  }
  dds_qset_durability(
      qos, spec.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  const int32_t depth = static_cast<int32_t>(spec.depth == 0 ? 1 : spec.depth);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
  // Keyless: one instance. Nothing from the wire makes DDS hold more than depth samples.
  dds_qset_resource_limits(qos, depth, 1, depth);
  if (spec.ignore_own) dds_qset_ignorelocal(qos, DDS_IGNORELOCAL_PARTICIPANT);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &xcdr1);
  return qos;
}

// Topics are created per endpoint: Cyclone hands back the same topic for the same name and
// type, and a ROS name is known only at run time.
Result<dds_entity_t> makeTopic(const Participant& participant, const dds_topic_descriptor_t* desc,
                               const std::string& ros_name) {
  if (auto e = validateRosName(ros_name)) return *e;
  const std::string name = ddsTopicName(ros_name);
  const dds_entity_t t =
      dds_create_topic(participant.handle(), desc, name.c_str(), nullptr, nullptr);
  if (t < 0) return ddsError("dds_create_topic(" + name + ")", t);
  return t;
}

}  // namespace

Status validateRosName(std::string_view name) {
  if (name.empty()) return makeError("ros_name", "empty");
  if (name.size() > 200) return makeError("ros_name", "longer than 200 characters");
  size_t segment = 0;  // characters in the current segment
  for (size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (c == '/') {
      if (segment == 0) {
        return makeError("ros_name", "'" + std::string(name) + "' has an empty segment");
      }
      segment = 0;
      continue;
    }
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_';
    if (!ok) {
      return makeError("ros_name", "'" + std::string(name) + "': character '" + std::string(1, c) +
                                       "' is not in [A-Za-z0-9_/]");
    }
    if (segment == 0 && std::isdigit(static_cast<unsigned char>(c))) {
      return makeError("ros_name", "'" + std::string(name) + "': a segment starts with a digit");
    }
    ++segment;
  }
  if (segment == 0) return makeError("ros_name", "'" + std::string(name) + "' ends with '/'");
  return std::nullopt;
}

std::string ddsTopicName(std::string_view ros_name) { return "rt/" + std::string(ros_name); }

// ---------------------------------------------------------------- Ros2Writer

template <typename Msg>
Result<Ros2Writer<Msg>> Ros2Writer<Msg>::create(std::shared_ptr<Participant> participant,
                                                const std::string& ros_name, Ros2Qos qos_spec) {
  if (!participant) return makeError("dds", "null participant");
  auto topic = makeTopic(*participant, idl::Traits<Msg>::descriptor(), ros_name);
  if (!topic) return topic.error();
  dds_qos_t* qos = makeQos(qos_spec, participant->config());
  // The participant as parent: an implicit publisher in the default partition, as ROS 2 has.
  const dds_entity_t w = dds_create_writer(participant->handle(), *topic, qos, nullptr);
  dds_delete_qos(qos);
  if (w < 0) return ddsError("dds_create_writer(" + ddsTopicName(ros_name) + ")", w);
  Ros2Writer writer;
  writer.participant_ = std::move(participant);
  writer.ros_name_ = ros_name;
  writer.writer_ = w;
  return writer;
}

template <typename Msg>
Ros2Writer<Msg>::Ros2Writer(Ros2Writer&& other) noexcept
    : participant_(std::move(other.participant_)),
      ros_name_(std::move(other.ros_name_)),
      writer_(other.writer_) {
  other.writer_ = 0;
}

template <typename Msg>
Ros2Writer<Msg>& Ros2Writer<Msg>::operator=(Ros2Writer&& other) noexcept {
  if (this != &other) {
    if (writer_ > 0) dds_delete(writer_);
    participant_ = std::move(other.participant_);
    ros_name_ = std::move(other.ros_name_);
    writer_ = other.writer_;
    other.writer_ = 0;
  }
  return *this;
}

template <typename Msg>
Ros2Writer<Msg>::~Ros2Writer() {
  if (writer_ > 0) dds_delete(writer_);
}

template <typename Msg>
Status Ros2Writer<Msg>::write(const Msg& message) {
  if (writer_ <= 0) return makeError("dds", "writer not open");
  typename idl::Traits<Msg>::Idl sample{};
  idl::Arena arena;
  idl::lower(message, sample, arena);
  const dds_return_t rc = dds_write(writer_, &sample);
  if (rc < 0) return ddsError("dds_write(" + ddsTopicName(ros_name_) + ")", rc);
  return std::nullopt;
}

template <typename Msg>
uint32_t Ros2Writer<Msg>::matchedReaders() const {
  return protocol::detail::matchedReaders(writer_);
}

template <typename Msg>
bool Ros2Writer<Msg>::waitForReaders(uint32_t count, std::chrono::milliseconds timeout) const {
  return waitUntil(timeout, [&] { return matchedReaders() >= count; });
}

template <typename Msg>
bool Ros2Writer<Msg>::waitForAcks(std::chrono::milliseconds timeout) const {
  return protocol::detail::waitForAcks(writer_, timeout);
}

// ---------------------------------------------------------------- Ros2Reader

template <typename Msg>
Result<Ros2Reader<Msg>> Ros2Reader<Msg>::create(std::shared_ptr<Participant> participant,
                                                const std::string& ros_name, Ros2Qos qos_spec) {
  if (!participant) return makeError("dds", "null participant");
  auto topic = makeTopic(*participant, idl::Traits<Msg>::descriptor(), ros_name);
  if (!topic) return topic.error();
  Ros2Reader reader;
  reader.participant_ = participant;
  reader.ros_name_ = ros_name;
  reader.senders_ = std::make_shared<protocol::detail::SenderCache>();
  dds_qos_t* qos = makeQos(qos_spec, participant->config());
  // The participant as parent: an implicit subscriber in the default partition, as ROS 2 has.
  protocol::detail::ReaderHandles h;
  auto e = protocol::detail::openReader(participant->handle(), participant->handle(), *topic, qos,
                                        reader.senders_.get(), ddsTopicName(ros_name), &h);
  dds_delete_qos(qos);
  reader.reader_ = h.reader;
  reader.waitset_ = h.waitset;
  reader.condition_ = h.condition;
  if (e) return *e;  // the destructor closes what was made
  return reader;
}

template <typename Msg>
Ros2Reader<Msg>::Ros2Reader(Ros2Reader&& other) noexcept
    : participant_(std::move(other.participant_)),
      senders_(std::move(other.senders_)),
      ros_name_(std::move(other.ros_name_)),
      reader_(other.reader_),
      waitset_(other.waitset_),
      condition_(other.condition_) {
  other.reader_ = other.waitset_ = other.condition_ = 0;
}

template <typename Msg>
Ros2Reader<Msg>& Ros2Reader<Msg>::operator=(Ros2Reader&& other) noexcept {
  if (this != &other) {
    close();
    participant_ = std::move(other.participant_);
    senders_ = std::move(other.senders_);
    ros_name_ = std::move(other.ros_name_);
    reader_ = other.reader_;
    waitset_ = other.waitset_;
    condition_ = other.condition_;
    other.reader_ = other.waitset_ = other.condition_ = 0;
  }
  return *this;
}

template <typename Msg>
void Ros2Reader<Msg>::close() {
  protocol::detail::ReaderHandles h{reader_, waitset_, condition_};
  protocol::detail::closeReader(&h);
  reader_ = waitset_ = condition_ = 0;
}

template <typename Msg>
Ros2Reader<Msg>::~Ros2Reader() {
  close();
}

template <typename Msg>
Ros2Batch<Msg> Ros2Reader<Msg>::take(size_t max_samples) {
  using Idl = typename idl::Traits<Msg>::Idl;
  Ros2Batch<Msg> batch;
  if (reader_ <= 0 || max_samples == 0) return batch;
  std::vector<void*> samples(max_samples, nullptr);  // null first pointer: DDS lends memory
  std::vector<dds_sample_info_t> infos(max_samples);
  const dds_return_t n = dds_take(reader_, samples.data(), infos.data(), max_samples,
                                  static_cast<uint32_t>(max_samples));
  if (n < 0) {
    batch.rejected.push_back(ddsError("dds_take(" + ddsTopicName(ros_name_) + ")", n));
    return batch;
  }
  for (dds_return_t i = 0; i < n; ++i) {
    if (!infos[i].valid_data) continue;  // keyless: only "writer gone" notices
    Msg message;
    idl::raise(*static_cast<const Idl*>(samples[i]), message);
    batch.messages.push_back(std::move(message));
    batch.senders.push_back(senders_->lookup(reader_, infos[i].publication_handle));
  }
  dds_return_loan(reader_, samples.data(), n);
  return batch;
}

template <typename Msg>
bool Ros2Reader<Msg>::waitForData(std::chrono::milliseconds timeout) {
  return protocol::detail::waitForData(waitset_, timeout);
}

template <typename Msg>
uint32_t Ros2Reader<Msg>::matchedWriters() const {
  return protocol::detail::matchedWriters(reader_);
}

template <typename Msg>
bool Ros2Reader<Msg>::waitForWriters(uint32_t count, std::chrono::milliseconds timeout) const {
  return waitUntil(timeout, [&] { return matchedWriters() >= count; });
}

#define GS_ROS2_INSTANTIATE(MSG)  \
  template class Ros2Writer<MSG>; \
  template class Ros2Reader<MSG>;
GS_ROS2_INSTANTIATE(String)
GS_ROS2_INSTANTIATE(Clock)
GS_ROS2_INSTANTIATE(PoseStamped)
GS_ROS2_INSTANTIATE(TFMessage)
GS_ROS2_INSTANTIATE(Image)
GS_ROS2_INSTANTIATE(CameraInfo)
GS_ROS2_INSTANTIATE(Path)
GS_ROS2_INSTANTIATE(Marker)
GS_ROS2_INSTANTIATE(MarkerArray)
#undef GS_ROS2_INSTANTIATE

}  // namespace gs::protocol::ros2
