#include <gtest/gtest.h>

#include "gs/protocol/dds.h"

namespace gs::protocol {
namespace {

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(DdsConfig, LoopbackIsUnicastOnLo) {
  DdsConfig c;
  c.max_participants = 12;
  const std::string xml = cycloneConfigXml(c);
  EXPECT_TRUE(contains(xml, R"(<NetworkInterface address="127.0.0.1"/>)")) << xml;
  EXPECT_TRUE(contains(xml, "<AllowMulticast>false</AllowMulticast>")) << xml;
  EXPECT_TRUE(contains(xml, R"(<Peer address="127.0.0.1"/>)")) << xml;
  EXPECT_TRUE(contains(xml, "<ParticipantIndex>auto</ParticipantIndex>")) << xml;
  EXPECT_TRUE(contains(xml, "<MaxAutoParticipantIndex>11</MaxAutoParticipantIndex>")) << xml;
}

TEST(DdsConfig, LanUsesNamedInterfaceMulticastAndPeers) {
  DdsConfig c;
  c.network = DdsNetwork::kLan;
  c.network_interface = "eth0";
  c.peers = {"10.0.0.7", "uav3.local"};
  std::string xml = cycloneConfigXml(c);
  EXPECT_TRUE(contains(xml, R"(<NetworkInterface name="eth0"/>)")) << xml;
  EXPECT_TRUE(contains(xml, "<AllowMulticast>true</AllowMulticast>")) << xml;
  EXPECT_TRUE(contains(xml, R"(<Peer address="10.0.0.7"/><Peer address="uav3.local"/>)")) << xml;
  EXPECT_FALSE(contains(xml, "127.0.0.1")) << xml;

  c.network_interface = "192.168.1.20";
  c.lan_multicast = false;
  xml = cycloneConfigXml(c);
  EXPECT_TRUE(contains(xml, R"(<NetworkInterface address="192.168.1.20"/>)")) << xml;
  EXPECT_TRUE(contains(xml, "<AllowMulticast>false</AllowMulticast>")) << xml;

  c.network_interface.clear();
  EXPECT_TRUE(contains(cycloneConfigXml(c), R"(autodetermine="true")"));
}

TEST(DdsConfig, SampleSizeIsBoundedByTheFrameLimit) {
  DdsConfig c;
  const std::string xml = cycloneConfigXml(c);
  const uint64_t expected = c.limits.max_image_pixels * 2 + 65536;
  EXPECT_NE(xml.find("<MaxSampleSize>" + std::to_string(expected) + "B</MaxSampleSize>"),
            std::string::npos)
      << xml;
  c.max_sample_bytes = 1000000;
  EXPECT_NE(cycloneConfigXml(c).find("<MaxSampleSize>1000000B</MaxSampleSize>"), std::string::npos);
}

TEST(DdsConfig, EnvironmentModeGeneratesNothing) {
  DdsConfig c;
  c.network = DdsNetwork::kEnvironment;
  EXPECT_EQ(cycloneConfigXml(c), "");
}

TEST(DdsConfig, RejectsWhatCannotGoIntoXml) {
  DdsConfig c;
  c.network_interface = R"(eth0"/><Evil)";
  Status e = validateDdsConfig(c);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->field, "network_interface");
  c = DdsConfig{};
  c.peers = {"10.0.0.1", "a b"};
  e = validateDdsConfig(c);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->field, "peers[1]");
  c = DdsConfig{};
  c.domain_id = kMaxDomainId + 1;
  e = validateDdsConfig(c);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->field, "domain_id");
}

TEST(DdsConfig, ParticipantCreationReportsBadConfigInsteadOfCrashing) {
  DdsConfig c;
  c.domain_id = 1000;
  auto p = Participant::create(c);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().field, "domain_id");
}

TEST(DdsConfig, NetworkNamesRoundTrip) {
  for (DdsNetwork n : {DdsNetwork::kLoopback, DdsNetwork::kLan, DdsNetwork::kEnvironment}) {
    auto parsed = ddsNetworkFromString(toString(n));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, n);
  }
  auto bad = ddsNetworkFromString("wifi");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().field, "network");
}

TEST(DdsConfig, PidDomainIsInRange) {
  const uint32_t d = domainIdFromPid();
  EXPECT_GE(d, 1u);
  EXPECT_LE(d, kMaxDomainId);
}

}  // namespace
}  // namespace gs::protocol
