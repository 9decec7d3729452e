// DDS Security (issue 23 item 1) with Cyclone's builtin plugins: the fleet keys `gsd keys init`
// makes, and what they let through — only participants of the fleet's identity CA, each only on
// the topics its permissions grant, with a GUID the station can bind to a UAV id.

#include <gtest/gtest.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include "gs/protocol/dds.h"
#include "gs/protocol/fleet_keys.h"

#include "sample_messages.h"

namespace gs::protocol {
namespace {

namespace fs = std::filesystem;
using namespace gs::protocol::testing;
using namespace std::chrono_literals;

// One fleet of keys per test binary run; a second, foreign fleet for the wrong-CA case.
class DdsSecurity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("gs-security-" + std::to_string(getpid()));
    fs::remove_all(root_);
    FleetKeysOptions o;
    o.uavs = 2;
    o.partition = partition();
    ASSERT_FALSE(makeFleetKeys(root_ / "fleet", o));
    ASSERT_FALSE(makeFleetKeys(root_ / "foreign", o));
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static std::string partition() { return "gs-sec-" + std::to_string(getpid()); }
  static fs::path fleet() { return root_ / "fleet"; }

  static DdsConfig config(const fs::path& dir, const std::string& identity) {
    DdsConfig c;
    c.domain_id = domainIdFromPid();
    c.partition = partition();
    c.security_dir = dir.string();
    c.security_identity = identity;
    return c;
  }
  static std::shared_ptr<Participant> participant(const DdsConfig& c) {
    auto p = Participant::create(c);
    EXPECT_TRUE(p.ok()) << p.error().message();
    return p.ok() ? *p : nullptr;
  }

  // Hellos the station's reader gets within `timeout`, with their senders.
  static Batch<UavHello> hellosWithin(Reader<UavHello>& reader, std::chrono::milliseconds timeout) {
    Batch<UavHello> all;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (all.messages.empty() && std::chrono::steady_clock::now() < deadline) {
      reader.waitForData(50ms);
      Batch<UavHello> b = reader.take();
      for (auto& m : b.messages) all.messages.push_back(m);
      for (auto& s : b.senders) all.senders.push_back(s);
    }
    return all;
  }

  static fs::path root_;
};
fs::path DdsSecurity::root_;

TEST_F(DdsSecurity, KeysInitWritesEveryFileWithPrivateKeysOwnerOnly) {
  for (const std::string who : {"station", "uav0", "uav1"}) {
    auto files = securityFiles(fleet(), who);
    ASSERT_TRUE(files.ok()) << files.error().message();
    struct stat st {};
    ASSERT_EQ(::stat(files->private_key.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0600u) << who;
  }
  struct stat st {};
  ASSERT_EQ(::stat((fleet() / "identity_ca_key.pem").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_FALSE(securityFiles(fleet(), "uav2").ok()) << "only 2 UAV identities were made";
  // Never overwrites a fleet.
  auto again = makeFleetKeys(fleet(), FleetKeysOptions{});
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->field, "dir");
}

TEST_F(DdsSecurity, DocumentsAreSignedByThePermissionsCaOnly) {
  auto verifies = [](const fs::path& doc, const fs::path& ca_pem) {
    BIO* in = BIO_new_file(doc.c_str(), "r");
    BIO* content = nullptr;
    PKCS7* p7 = SMIME_read_PKCS7(in, &content);
    FILE* f = fopen(ca_pem.c_str(), "r");
    X509* ca = PEM_read_X509(f, nullptr, nullptr, nullptr);
    fclose(f);
    X509_STORE* store = X509_STORE_new();
    X509_STORE_add_cert(store, ca);
    const bool ok = p7 && PKCS7_verify(p7, nullptr, store, content, nullptr, PKCS7_TEXT) == 1;
    X509_STORE_free(store);
    X509_free(ca);
    PKCS7_free(p7);
    BIO_free(content);
    BIO_free(in);
    return ok;
  };
  EXPECT_TRUE(verifies(fleet() / "governance.p7s", fleet() / "permissions_ca.pem"));
  EXPECT_TRUE(verifies(fleet() / "uav1/permissions.p7s", fleet() / "permissions_ca.pem"));
  EXPECT_FALSE(verifies(fleet() / "uav1/permissions.p7s", root_ / "foreign/permissions_ca.pem"));
  EXPECT_FALSE(verifies(fleet() / "uav1/permissions.p7s", fleet() / "identity_ca.pem"));
}

// Runs gs-dds-probe (a participant in a process of its own: Cyclone allows one security
// configuration per domain and process) and returns what it reported.
nlohmann::json probe(const DdsConfig& c, uint32_t hello_id, int wait_ms = 8000) {
  const fs::path exe = fs::read_symlink("/proc/self/exe").parent_path() / "gs-dds-probe";
  std::string cmd = exe.string() + " --domain " + std::to_string(c.domain_id) + " --partition " +
                    c.partition + " --hello-id " + std::to_string(hello_id) + " --wait-ms " +
                    std::to_string(wait_ms);
  if (!c.security_dir.empty()) {
    cmd += " --security " + c.security_dir + " --identity " + c.security_identity;
  }
  std::string out;
  if (FILE* f = popen((cmd + " 2>/dev/null").c_str(), "r")) {
    char buf[512];
    while (fgets(buf, sizeof(buf), f)) out += buf;
    pclose(f);
  }
  return nlohmann::json::parse(out, nullptr, false);
}

TEST_F(DdsSecurity, AuthenticatedSenderCarriesItsCertificatesGuidPrefix) {
  auto station = participant(config(fleet(), "station"));
  ASSERT_TRUE(station);
  auto reader = Reader<UavHello>::create(station);
  ASSERT_TRUE(reader.ok()) << reader.error().message();
  auto uav1 = authenticatedGuidPrefix(fleet() / "uav1/cert.pem");
  auto uav0 = authenticatedGuidPrefix(fleet() / "uav0/cert.pem");
  ASSERT_TRUE(uav1.ok() && uav0.ok());
  EXPECT_NE(*uav0, *uav1);

  // UAV 1 as itself, then UAV 1's certificate claiming id 0: both arrive (DDS permissions
  // cannot restrict a key), each with uav1's prefix, which is what FleetRegistry binds.
  for (uint32_t claimed : {1u, 0u}) {
    const auto report = probe(config(fleet(), "uav1"), claimed);
    ASSERT_TRUE(report.value("matched", false)) << report.dump();
    Batch<UavHello> got = hellosWithin(*reader, 5s);
    ASSERT_EQ(got.messages.size(), 1u);
    EXPECT_EQ(got.messages[0].uav_id, claimed);
    EXPECT_EQ(got.senders[0].substr(0, 12), *uav1);
  }
  auto all = fleetGuidPrefixes(fleet());
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 2u);
  EXPECT_EQ(all->at(0), *uav0);
  EXPECT_EQ(all->at(1), *uav1);
}

TEST_F(DdsSecurity, ParticipantWithoutCertificateOrFromAnotherCaCannotSpeak) {
  auto station = participant(config(fleet(), "station"));
  ASSERT_TRUE(station);
  auto reader = Reader<UavHello>::create(station);
  ASSERT_TRUE(reader.ok());
  DdsConfig plain = config(fleet(), "");
  plain.security_dir.clear();
  for (const DdsConfig& intruder : {plain, config(root_ / "foreign", "uav0")}) {
    const auto report = probe(intruder, 0, 4000);
    ASSERT_TRUE(report.value("participant", false)) << report.dump();
    EXPECT_FALSE(report.value("matched", true)) << "an outsider matched the station";
    EXPECT_TRUE(hellosWithin(*reader, 1s).messages.empty()) << "an outsider's hello arrived";
  }
}

TEST_F(DdsSecurity, UavMayNotWriteTheStationsTopics) {
  auto station = participant(config(fleet(), "station"));
  ASSERT_TRUE(station);
  auto reader = Reader<UavHello>::create(station);
  ASSERT_TRUE(reader.ok());
  // Access control refuses the writer at creation: a UAV cannot forge plans or the clock.
  const auto report = probe(config(fleet(), "uav0"), 0);
  EXPECT_TRUE(report.value("hello_writer", false)) << report.dump();
  EXPECT_FALSE(report.value("plan_writer", true)) << report.dump();
  EXPECT_FALSE(report.value("tick_writer", true)) << report.dump();
  // The same on the ROS 2 wire: no plans, no clock, and no other UAV's topics.
  EXPECT_FALSE(report.value("ros2_plan_writer", true)) << report.dump();
  EXPECT_FALSE(report.value("ros2_clock_writer", true)) << report.dump();
  EXPECT_TRUE(report.value("ros2_uav0_pose_writer", false)) << report.dump();
  EXPECT_FALSE(report.value("ros2_uav1_pose_writer", true)) << report.dump();
}

TEST_F(DdsSecurity, StationMayWriteItsRos2TopicsButNotAUavs) {
  const auto report = probe(config(fleet(), "station"), 0, 500);
  EXPECT_TRUE(report.value("ros2_plan_writer", false)) << report.dump();
  EXPECT_TRUE(report.value("ros2_clock_writer", false)) << report.dump();
  EXPECT_FALSE(report.value("ros2_uav0_pose_writer", true)) << report.dump();
  EXPECT_TRUE(report.value("ros2_tf_reader", false)) << report.dump();  // UAVs' poses as tf
}

TEST_F(DdsSecurity, MissingFilesAreAClearError) {
  auto p = Participant::create(config(fleet(), "uav7"));
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message().find("uav7/cert.pem"), std::string::npos) << p.error().message();
  auto prefix = authenticatedGuidPrefix(fleet() / "nope.pem");
  EXPECT_FALSE(prefix.ok());
}

}  // namespace
}  // namespace gs::protocol
