// ROS 2 endpoints as other DDS tools see them: the DDS built-in topics (what `ros2 topic list`
// and rmw_cyclonedds match on) show rt/ names, ROS 2's type names, keyless endpoints, XCDR1
// only, no partition and ROS 2's QoS. Samples cross between participants, also when the
// participant's native topics sit in a partition.

#include "gs/protocol/ros2/dds.h"

#include <dds/dds.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <thread>

namespace gs::protocol::ros2 {
namespace {

using namespace std::chrono_literals;

DdsConfig testConfig(const std::string& partition = "") {
  DdsConfig c;
  c.domain_id = domainIdFromPid();
  c.partition = partition;
  return c;
}

std::shared_ptr<Participant> participant(const DdsConfig& c = testConfig()) {
  auto p = Participant::create(c);
  EXPECT_TRUE(p.ok()) << p.error().message();
  return p.ok() ? *p : nullptr;
}

// ROS names unique to this process: the endpoints have no partition to keep test runs apart.
std::string rosName(const std::string& name) { return "t" + std::to_string(getpid()) + "/" + name; }

template <typename Msg>
Ros2Batch<Msg> receive(Ros2Reader<Msg>& reader, size_t count, std::chrono::milliseconds timeout) {
  Ros2Batch<Msg> all;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (all.messages.size() < count && std::chrono::steady_clock::now() < deadline) {
    reader.waitForData(50ms);
    auto b = reader.take();
    for (auto& m : b.messages) all.messages.push_back(std::move(m));
    for (auto& s : b.senders) all.senders.push_back(std::move(s));
  }
  return all;
}

Path samplePath() {
  Path path;
  path.header = {{40, 0}, "map"};
  PoseStamped p;
  p.header = {{40, 0}, "map"};
  p.pose.position = {1, 2, 3};
  path.poses = {p, p};
  path.poses[1].pose.position.z = 4;
  return path;
}

TEST(Ros2Names, RosNamesAreCheckedAndPrefixed) {
  EXPECT_EQ(ddsTopicName("uav0/plan"), "rt/uav0/plan");
  EXPECT_FALSE(validateRosName("uav0/camera/depth/image_rect_raw"));
  for (const char* bad :
       {"", "/uav0", "uav0/", "uav0//plan", "uav 0", "0uav", "uav0/1x", "uav0/plan\n", "ü"}) {
    auto e = validateRosName(bad);
    ASSERT_TRUE(e) << "accepted '" << bad << "'";
    EXPECT_EQ(e->field, "ros_name");
  }
  EXPECT_TRUE(validateRosName(std::string(201, 'a')));
  auto p = participant();
  ASSERT_TRUE(p);
  EXPECT_FALSE((Ros2Writer<Path>::create(p, "bad name", Ros2Qos::latched()).ok()));
}

TEST(Ros2Dds, LatchedPlanReachesALateReaderInAnotherPartitionlessParticipant) {
  // The station's native topics sit in a partition; its ROS 2 endpoints must not.
  auto station = participant(testConfig("gs-test-" + std::to_string(getpid())));
  auto tool = participant();
  ASSERT_TRUE(station && tool);
  auto writer = Ros2Writer<Path>::create(station, rosName("uav0/plan"), Ros2Qos::latched());
  ASSERT_TRUE(writer.ok()) << writer.error().message();
  ASSERT_FALSE(writer->write(samplePath()));
  // Subscribed after the write: transient-local keeps the newest plan for it.
  auto reader = Ros2Reader<Path>::create(tool, rosName("uav0/plan"), Ros2Qos::latched());
  ASSERT_TRUE(reader.ok()) << reader.error().message();
  auto got = receive(*reader, 1, 5s);
  ASSERT_EQ(got.messages.size(), 1u);
  EXPECT_EQ(got.messages[0], samplePath());
  EXPECT_EQ(got.senders[0].size(), 32u);  // the station's participant GUID, hex
}

TEST(Ros2Dds, SensorDataIsBestEffortAndStillDelivered) {
  auto uav = participant();
  auto station = participant();
  ASSERT_TRUE(uav && station);
  auto reader = Ros2Reader<Image>::create(station, rosName("uav0/camera/depth/image_rect_raw"),
                                          Ros2Qos::sensorData());
  auto writer = Ros2Writer<Image>::create(uav, rosName("uav0/camera/depth/image_rect_raw"),
                                          Ros2Qos::sensorData());
  ASSERT_TRUE(reader.ok() && writer.ok());
  ASSERT_TRUE(writer->waitForReaders(1, 5s));
  Image image;
  image.header = {{1, 2}, "uav0/camera"};
  image.width = 4;
  image.height = 2;
  image.encoding = "16UC1";
  image.step = 8;
  image.data.assign(16, 7);
  // Best effort on loopback: a few writes so that one surely lands.
  Ros2Batch<Image> got;
  for (int i = 0; i < 20 && got.messages.empty(); ++i) {
    ASSERT_FALSE(writer->write(image));
    got = receive(*reader, 1, 100ms);
  }
  ASSERT_FALSE(got.messages.empty());
  EXPECT_EQ(got.messages[0], image);
}

// What the DCPSPublication / DCPSSubscription built-in topics say about an endpoint.
struct SeenEndpoint {
  bool found = false;
  std::string type_name;
  uint8_t entity_kind = 0;  // last byte of the endpoint GUID: 0x03/0x04 = keyless writer/reader
  dds_reliability_kind_t reliability{};
  dds_durability_kind_t durability{};
  dds_history_kind_t history{};
  int32_t depth = 0;
  std::vector<dds_data_representation_id_t> representations;
  uint32_t partitions = 0;
};

SeenEndpoint seenEndpoint(dds_entity_t participant, dds_entity_t builtin_topic,
                          const std::string& topic_name) {
  SeenEndpoint seen;
  const dds_entity_t reader = dds_create_reader(participant, builtin_topic, nullptr, nullptr);
  EXPECT_GT(reader, 0);
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (!seen.found && std::chrono::steady_clock::now() < deadline) {
    void* samples[16] = {nullptr};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_read(reader, samples, infos, 16, 16);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      if (ep->topic_name == nullptr || topic_name != ep->topic_name) continue;
      seen.found = true;
      seen.type_name = ep->type_name ? ep->type_name : "";
      seen.entity_kind = ep->key.v[15];
      dds_qget_reliability(ep->qos, &seen.reliability, nullptr);
      dds_qget_durability(ep->qos, &seen.durability);
      dds_qget_history(ep->qos, &seen.history, &seen.depth);
      uint32_t nrep = 0;
      dds_data_representation_id_t* reps = nullptr;
      if (dds_qget_data_representation(ep->qos, &nrep, &reps)) {
        seen.representations.assign(reps, reps + nrep);
        dds_free(reps);
      }
      char** parts = nullptr;
      if (dds_qget_partition(ep->qos, &seen.partitions, &parts)) {
        for (uint32_t k = 0; k < seen.partitions; ++k) dds_free(parts[k]);
        dds_free(parts);
      }
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    if (!seen.found) std::this_thread::sleep_for(20ms);
  }
  dds_delete(reader);
  return seen;
}

TEST(Ros2Dds, BuiltinTopicsShowRos2NamesTypesKeylessXcdr1AndQos) {
  auto station = participant(testConfig("gs-test-" + std::to_string(getpid())));
  auto observer = participant();
  ASSERT_TRUE(station && observer);
  auto plan = Ros2Writer<Path>::create(station, rosName("uav0/plan"), Ros2Qos::latched());
  auto tf = Ros2Writer<TFMessage>::create(station, rosName("tf"), Ros2Qos::tf());
  auto depth = Ros2Reader<Image>::create(station, rosName("uav0/camera/depth/image_rect_raw"),
                                         Ros2Qos::sensorData());
  ASSERT_TRUE(plan.ok() && tf.ok() && depth.ok());

  const SeenEndpoint p = seenEndpoint(observer->handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION,
                                      "rt/" + rosName("uav0/plan"));
  ASSERT_TRUE(p.found);
  EXPECT_EQ(p.type_name, "nav_msgs::msg::dds_::Path_");
  EXPECT_EQ(p.entity_kind, 0x03);  // writer, no key
  EXPECT_EQ(p.reliability, DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(p.durability, DDS_DURABILITY_TRANSIENT_LOCAL);
  EXPECT_EQ(p.history, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(p.depth, 1);
  EXPECT_EQ(p.representations,
            std::vector<dds_data_representation_id_t>{DDS_DATA_REPRESENTATION_XCDR1});
  EXPECT_EQ(p.partitions, 0u);

  const SeenEndpoint t =
      seenEndpoint(observer->handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, "rt/" + rosName("tf"));
  ASSERT_TRUE(t.found);
  EXPECT_EQ(t.type_name, "tf2_msgs::msg::dds_::TFMessage_");
  EXPECT_EQ(t.durability, DDS_DURABILITY_VOLATILE);
  EXPECT_EQ(t.depth, 100);

  const SeenEndpoint d = seenEndpoint(observer->handle(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION,
                                      "rt/" + rosName("uav0/camera/depth/image_rect_raw"));
  ASSERT_TRUE(d.found);
  EXPECT_EQ(d.type_name, "sensor_msgs::msg::dds_::Image_");
  EXPECT_EQ(d.entity_kind, 0x04);  // reader, no key
  EXPECT_EQ(d.reliability, DDS_RELIABILITY_BEST_EFFORT);
  EXPECT_EQ(d.durability, DDS_DURABILITY_VOLATILE);
  EXPECT_EQ(d.depth, 5);
  EXPECT_EQ(d.partitions, 0u);
}

}  // namespace
}  // namespace gs::protocol::ros2
