#pragma once
// ROS 2 topics on a gs::protocol::Participant: the DDS endpoints a ROS 2 node (rmw_cyclonedds)
// matches without a bridge. What makes them ROS 2 endpoints:
//   - topic name "rt/" + the ROS name (e.g. "rt/uav0/plan"), type name <pkg>::msg::dds_::<T>_;
//   - keyless, final, XCDR1 data representation, no type information;
//   - no partition (ROS 2 uses none): these endpoints sit outside DdsConfig::partition, on
//     the participant's default publisher and subscriber;
//   - the QoS profiles ROS 2 publishes with (Ros2Qos below).
// The participant's network, domain and DDS Security apply unchanged.
// Readers hand over samples Cyclone decoded from well-formed CDR; what the values mean is
// checked by the caller (gs/protocol/ros2/convert.h), which names the UAV and the field.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "gs/protocol/dds.h"
#include "gs/protocol/result.h"
#include "gs/protocol/ros2/messages.h"

namespace gs::protocol::ros2 {

struct Ros2Qos {
  bool reliable = true;
  bool transient_local = false;
  uint32_t depth = 10;  // keep-last
  // Readers: skip samples this participant wrote itself (a station reading rt/tf, which it
  // also writes). Not a ROS 2 QoS: DDS's ignore-local.
  bool ignore_own = false;

  // rclcpp's profiles: SensorDataQoS (cameras, poses), the default (reliable, volatile, 10),
  // the profile of latched topics (plans: a late subscriber gets the newest), tf's, /clock's.
  static Ros2Qos sensorData() { return {false, false, 5}; }
  static Ros2Qos reliableDefault() { return {true, false, 10}; }
  static Ros2Qos latched() { return {true, true, 1}; }
  static Ros2Qos tf() { return {true, false, 100}; }
  static Ros2Qos clock() { return {false, false, 1}; }  // rclcpp::ClockQoS
};

// A ROS name: non-empty segments of [A-Za-z0-9_] separated by '/', no leading digit, no
// leading or trailing '/', at most 200 characters. "uav0/plan" -> "rt/uav0/plan".
Status validateRosName(std::string_view name);
std::string ddsTopicName(std::string_view ros_name);

template <typename Msg>
class Ros2Writer {
 public:
  static Result<Ros2Writer> create(std::shared_ptr<Participant> participant,
                                   const std::string& ros_name, Ros2Qos qos);
  Ros2Writer(Ros2Writer&& other) noexcept;
  Ros2Writer& operator=(Ros2Writer&& other) noexcept;
  ~Ros2Writer();

  Status write(const Msg& message);
  uint32_t matchedReaders() const;
  bool waitForReaders(uint32_t count, std::chrono::milliseconds timeout) const;
  // Reliable delivery to every matched reader acknowledged.
  bool waitForAcks(std::chrono::milliseconds timeout) const;
  const std::string& rosName() const { return ros_name_; }

 private:
  Ros2Writer() = default;
  std::shared_ptr<Participant> participant_;
  std::string ros_name_;
  int32_t writer_ = 0;
};

template <typename Msg>
struct Ros2Batch {
  std::vector<Msg> messages;         // in arrival order
  std::vector<std::string> senders;  // per message: the writing participant's GUID (hex)
  std::vector<Error> rejected;
  bool empty() const { return messages.empty() && rejected.empty(); }
};

template <typename Msg>
class Ros2Reader {
 public:
  static Result<Ros2Reader> create(std::shared_ptr<Participant> participant,
                                   const std::string& ros_name, Ros2Qos qos);
  Ros2Reader(Ros2Reader&& other) noexcept;
  Ros2Reader& operator=(Ros2Reader&& other) noexcept;
  ~Ros2Reader();

  Ros2Batch<Msg> take(size_t max_samples = 16);
  bool waitForData(std::chrono::milliseconds timeout);
  uint32_t matchedWriters() const;
  bool waitForWriters(uint32_t count, std::chrono::milliseconds timeout) const;
  const std::string& rosName() const { return ros_name_; }
  int32_t readCondition() const { return condition_; }  // for a protocol::WaitSet

 private:
  Ros2Reader() = default;
  void close();
  std::shared_ptr<Participant> participant_;
  std::shared_ptr<protocol::detail::SenderCache> senders_;
  std::string ros_name_;
  int32_t reader_ = 0;
  int32_t waitset_ = 0;
  int32_t condition_ = 0;
};

}  // namespace gs::protocol::ros2
