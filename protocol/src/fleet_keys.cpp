#include "gs/protocol/fleet_keys.h"

#include <fcntl.h>
#include <openssl/bio.h>
#include <openssl/ec.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/sha.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

namespace gs::protocol {
namespace {

namespace fs = std::filesystem;

template <typename T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

Error sslError(const std::string& what) {
  char buf[256] = "unknown error";
  if (unsigned long e = ERR_get_error()) ERR_error_string_n(e, buf, sizeof(buf));
  ERR_clear_error();
  return makeError("security", what + ": " + buf);
}

std::string bioText(BIO* bio) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio, &data);
  return std::string(data, static_cast<size_t>(n));
}

// Written with its final mode from the first byte: a private key is never world-readable.
Status writeFile(const fs::path& path, const std::string& text, mode_t mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0)
    return makeError("security", "cannot create " + path.string() + ": " + strerror(errno));
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n <= 0) {
      ::close(fd);
      return makeError("security", "cannot write " + path.string() + ": " + strerror(errno));
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    return makeError("security", "cannot write " + path.string() + ": " + strerror(errno));
  }
  return std::nullopt;
}

// EC P-256: one of the two key kinds Cyclone's PKI-DH plugin accepts (with RSA-2048), and fast.
Result<Key> newKey() {
  Key key(EVP_EC_gen("P-256"));
  if (!key) return sslError("EC P-256 key generation");
  return key;
}

struct Subject {
  std::string cn, o;
  std::string text() const { return "CN=" + cn + ",O=" + o; }
};

bool addExtension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (!ext) return false;
  const bool ok = X509_add_ext(cert, ext, -1) == 1;
  X509_EXTENSION_free(ext);
  return ok;
}

// A certificate for `key` under `subject`, signed by issuer_key (self-signed when issuer is
// null: a CA).
Result<Cert> newCertificate(const Subject& subject, EVP_PKEY* key, X509* issuer,
                            EVP_PKEY* issuer_key, int days) {
  Cert cert(X509_new());
  if (!cert) return sslError("X509_new");
  X509_set_version(cert.get(), 2);
  unsigned char serial[16];
  if (RAND_bytes(serial, sizeof(serial)) != 1) return sslError("serial number");
  serial[0] &= 0x7f;  // positive
  BIGNUM* bn = BN_bin2bn(serial, sizeof(serial), nullptr);
  BN_to_ASN1_INTEGER(bn, X509_get_serialNumber(cert.get()));
  BN_free(bn);
  X509_gmtime_adj(X509_getm_notBefore(cert.get()), -3600);  // tolerate an hour of clock skew
  X509_gmtime_adj(X509_getm_notAfter(cert.get()), static_cast<long>(days) * 86400);
  X509_set_pubkey(cert.get(), key);
  X509_NAME* name = X509_get_subject_name(cert.get());
  X509_NAME_add_entry_by_txt(name, "O", MBSTRING_UTF8,
                             reinterpret_cast<const unsigned char*>(subject.o.c_str()), -1, -1, 0);
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8,
                             reinterpret_cast<const unsigned char*>(subject.cn.c_str()), -1, -1, 0);
  X509* signer = issuer ? issuer : cert.get();
  X509_set_issuer_name(cert.get(), X509_get_subject_name(signer));
  const bool is_ca = issuer == nullptr;
  if (!addExtension(cert.get(), signer, NID_basic_constraints,
                    is_ca ? "critical,CA:TRUE" : "critical,CA:FALSE") ||
      !addExtension(cert.get(), signer, NID_key_usage,
                    is_ca ? "critical,keyCertSign,cRLSign,digitalSignature"
                          : "critical,digitalSignature,keyAgreement") ||
      !addExtension(cert.get(), signer, NID_subject_key_identifier, "hash")) {
    return sslError("certificate extensions");
  }
  if (X509_sign(cert.get(), issuer_key ? issuer_key : key, EVP_sha256()) == 0) {
    return sslError("signing the certificate of " + subject.text());
  }
  return cert;
}

std::string pem(X509* cert) {
  Bio bio(BIO_new(BIO_s_mem()));
  PEM_write_bio_X509(bio.get(), cert);
  return bioText(bio.get());
}

std::string pem(EVP_PKEY* key) {
  Bio bio(BIO_new(BIO_s_mem()));
  PEM_write_bio_PrivateKey(bio.get(), key, nullptr, nullptr, 0, nullptr, nullptr);
  return bioText(bio.get());
}

// S/MIME, detached, text mode: what `openssl smime -sign -text` writes and the access-control
// plugin verifies against the permissions CA.
Result<std::string> smimeSign(const std::string& document, X509* ca, EVP_PKEY* ca_key) {
  const int flags = PKCS7_DETACHED | PKCS7_TEXT;
  Bio in(BIO_new_mem_buf(document.data(), static_cast<int>(document.size())));
  Pkcs7 p7(PKCS7_sign(ca, ca_key, nullptr, in.get(), flags));
  if (!p7) return sslError("signing a permissions document");
  Bio again(BIO_new_mem_buf(document.data(), static_cast<int>(document.size())));
  Bio out(BIO_new(BIO_s_mem()));
  if (SMIME_write_PKCS7(out.get(), p7.get(), again.get(), flags) != 1) {
    return sslError("writing S/MIME");
  }
  return bioText(out.get());
}

std::string isoTime(std::time_t t) {
  char buf[32];
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::string domainsXml(const FleetKeysOptions& o) {
  return "<domains><id_range><min>" + std::to_string(o.domain_min) + "</min><max>" +
         std::to_string(o.domain_max) + "</max></id_range></domains>";
}

std::string governanceXml(const FleetKeysOptions& o) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_governance.xsd\">\n"
    << "  <domain_access_rules>\n    <domain_rule>\n      " << domainsXml(o) << "\n"
    << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
    << "      <enable_join_access_control>true</enable_join_access_control>\n"
    << "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
    << "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
    << "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
    << "      <topic_access_rules>\n        <topic_rule>\n"
    << "          <topic_expression>*</topic_expression>\n"
    << "          <enable_discovery_protection>true</enable_discovery_protection>\n"
    << "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
    << "          <enable_read_access_control>true</enable_read_access_control>\n"
    << "          <enable_write_access_control>true</enable_write_access_control>\n"
    // Submessages signed (no forged or replayed submessage is accepted), payloads encrypted.
    << "          <metadata_protection_kind>SIGN</metadata_protection_kind>\n"
    << "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
    << "        </topic_rule>\n      </topic_access_rules>\n"
    << "    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
  return x.str();
}

// The station's topics and the UAVs' (dds.cpp's Traits names).
const std::vector<std::string> kUavTopics = {"gs_UavHello", "gs_DepthFrame", "gs_UavState",
                                             "gs_StepDone"};
const std::vector<std::string> kStationTopics = {"gs_PathAssignment", "gs_MissionState",
                                                 "gs_ClockTick"};

// ROS 2 on the wire (protocol/ros2/dds.h): no partition, names under any namespace prefix.
// Each UAV may write only its own topics, as on the native wire.
std::vector<std::string> ros2UavPublishes(const std::string& uav) {
  // rt/tf is everyone's: the station takes a UAV's pose from it only from that UAV's
  // participant (FleetRegistry's identity check).
  return {"rt/*" + uav + "/camera/depth/*", "rt/*" + uav + "/pose", "rt/*" + uav + "/status",
          "rt/tf"};
}
std::vector<std::string> ros2UavSubscribes(const std::string& uav) {
  return {"rt/*" + uav + "/plan", "rt/*clock", "rt/*gs/mission_state"};
}
const std::vector<std::string> kRos2StationPublishes = {"rt/*uav*/plan", "rt/*clock", "rt/tf",
                                                        "rt/*gs/*"};
const std::vector<std::string> kRos2StationSubscribes = {"rt/*uav*/camera/depth/*", "rt/*uav*/pose",
                                                         "rt/*uav*/status", "rt/tf"};

// One publish or subscribe rule; an empty partition = the default partition (ROS 2's).
std::string rulePart(const char* tag, const std::vector<std::string>& topics,
                     const std::string& partition) {
  std::string x = std::string("        <") + tag + ">\n          <topics>";
  for (const auto& t : topics) x += "<topic>" + t + "</topic>";
  x += "</topics>\n";
  if (!partition.empty()) {
    x += "          <partitions><partition>" + partition + "</partition></partitions>\n";
  }
  return x + "        </" + tag + ">\n";
}

std::string permissionsXml(const FleetKeysOptions& o, const std::string& grant,
                           const Subject& subject, bool station) {
  const std::time_t now = std::time(nullptr);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_permissions.xsd\">\n"
    << "  <permissions>\n    <grant name=\"" << grant << "\">\n"
    << "      <subject_name>" << subject.text() << "</subject_name>\n"
    << "      <validity><not_before>" << isoTime(now - 3600) << "</not_before><not_after>"
    << isoTime(now + static_cast<std::time_t>(o.validity_days) * 86400)
    << "</not_after></validity>\n"
    << "      <allow_rule>\n        " << domainsXml(o) << "\n"
    << rulePart("publish", station ? kStationTopics : kUavTopics, o.partition)
    << rulePart("subscribe", station ? kUavTopics : kStationTopics, o.partition)
    << rulePart("publish", station ? kRos2StationPublishes : ros2UavPublishes(grant), "")
    << rulePart("subscribe", station ? kRos2StationSubscribes : ros2UavSubscribes(grant), "")
    << "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n"
    << "  </permissions>\n</dds>\n";
  return x.str();
}

Result<Cert> readCertificate(const fs::path& path) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) return makeError("security", "cannot read " + path.string() + ": " + strerror(errno));
  Cert cert(PEM_read_X509(f.get(), nullptr, nullptr, nullptr));
  if (!cert) return sslError("not a PEM certificate: " + path.string());
  return cert;
}

}  // namespace

std::string stationIdentity() { return "station"; }
std::string uavIdentity(uint32_t uav_id) { return "uav" + std::to_string(uav_id); }

Status makeFleetKeys(const fs::path& dir, const FleetKeysOptions& o) {
  if (o.uavs == 0 || o.uavs > 256) return makeError("uavs", "must be within 1..256");
  if (o.domain_min > o.domain_max || o.domain_max > 230) {
    return makeError("domain", "domain range must be within 0..230");
  }
  for (const std::string* s : {&o.fleet, &o.partition}) {
    if (s->empty() || s->size() > 64 || s->find_first_of("<>&\"',=/\\\n\r") != std::string::npos) {
      return makeError(s == &o.fleet ? "fleet" : "partition",
                       "must be 1..64 characters without < > & \" ' , = / \\ or newlines");
    }
  }
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_empty(dir, ec)) {
    return makeError("dir", dir.string() + " exists and is not empty (keys are never overwritten)");
  }
  fs::create_directories(dir, ec);
  if (ec) return makeError("dir", "cannot create " + dir.string() + ": " + ec.message());
  fs::permissions(dir, fs::perms::owner_all, ec);

  auto id_ca_key = newKey();
  auto perm_ca_key = newKey();
  if (!id_ca_key) return id_ca_key.error();
  if (!perm_ca_key) return perm_ca_key.error();
  auto id_ca =
      newCertificate({"identity-ca", o.fleet}, id_ca_key->get(), nullptr, nullptr, o.validity_days);
  auto perm_ca = newCertificate({"permissions-ca", o.fleet}, perm_ca_key->get(), nullptr, nullptr,
                                o.validity_days);
  if (!id_ca) return id_ca.error();
  if (!perm_ca) return perm_ca.error();
  const std::string governance = governanceXml(o);
  auto governance_signed = smimeSign(governance, perm_ca->get(), perm_ca_key->get());
  if (!governance_signed) return governance_signed.error();
  for (auto [name, text, mode] : std::vector<std::tuple<const char*, std::string, mode_t>>{
           {"identity_ca.pem", pem(id_ca->get()), 0644},
           {"identity_ca_key.pem", pem(id_ca_key->get()), 0600},
           {"permissions_ca.pem", pem(perm_ca->get()), 0644},
           {"permissions_ca_key.pem", pem(perm_ca_key->get()), 0600},
           {"governance.xml", governance, 0644},
           {"governance.p7s", *governance_signed, 0644}}) {
    if (auto e = writeFile(dir / name, text, mode)) return e;
  }

  std::vector<std::string> names = {stationIdentity()};
  for (uint32_t k = 0; k < o.uavs; ++k) names.push_back(uavIdentity(k));
  for (const std::string& who : names) {
    const Subject subject{who, o.fleet};
    auto key = newKey();
    if (!key) return key.error();
    auto cert =
        newCertificate(subject, key->get(), id_ca->get(), id_ca_key->get(), o.validity_days);
    if (!cert) return cert.error();
    const std::string perms = permissionsXml(o, who, subject, who == stationIdentity());
    auto perms_signed = smimeSign(perms, perm_ca->get(), perm_ca_key->get());
    if (!perms_signed) return perms_signed.error();
    const fs::path sub = dir / who;
    fs::create_directory(sub, ec);
    if (ec) return makeError("dir", "cannot create " + sub.string() + ": " + ec.message());
    fs::permissions(sub, fs::perms::owner_all, ec);
    for (auto [name, text, mode] : std::vector<std::tuple<const char*, std::string, mode_t>>{
             {"cert.pem", pem(cert->get()), 0644},
             {"key.pem", pem(key->get()), 0600},
             {"permissions.xml", perms, 0644},
             {"permissions.p7s", *perms_signed, 0644}}) {
      if (auto e = writeFile(sub / name, text, mode)) return e;
    }
  }
  return std::nullopt;
}

Result<SecurityFiles> securityFiles(const fs::path& dir, const std::string& identity) {
  SecurityFiles f{dir / "identity_ca.pem",    dir / "permissions_ca.pem",
                  dir / "governance.p7s",     dir / identity / "cert.pem",
                  dir / identity / "key.pem", dir / identity / "permissions.p7s"};
  for (const fs::path* p : {&f.identity_ca, &f.permissions_ca, &f.governance, &f.certificate,
                            &f.private_key, &f.permissions}) {
    if (::access(p->c_str(), R_OK) != 0) {
      return makeError("security", "missing or unreadable " + p->string() +
                                       " (make the fleet's keys with `gsd keys init DIR`)");
    }
  }
  return f;
}

Result<std::string> authenticatedGuidPrefix(const fs::path& certificate_pem) {
  auto cert = readCertificate(certificate_pem);
  if (!cert) return cert.error();
  unsigned char* der = nullptr;
  const int n = i2d_X509_NAME(X509_get_subject_name(cert->get()), &der);
  if (n <= 0) return sslError("subject of " + certificate_pem.string());
  unsigned char hash[SHA256_DIGEST_LENGTH];
  SHA256(der, static_cast<size_t>(n), hash);
  OPENSSL_free(der);
  // Bit 0x80, then the hash's first 47 bits: each byte takes the carry of the one before.
  static const char* kHex = "0123456789abcdef";
  std::string prefix;
  unsigned char carry = 0x80;
  for (int i = 0; i < 6; ++i) {
    const unsigned char b = static_cast<unsigned char>(carry | (hash[i] >> 1));
    carry = static_cast<unsigned char>(hash[i] << 7);
    prefix.push_back(kHex[b >> 4]);
    prefix.push_back(kHex[b & 15]);
  }
  return prefix;
}

Result<std::map<uint32_t, std::string>> fleetGuidPrefixes(const fs::path& dir) {
  std::map<uint32_t, std::string> out;
  for (uint32_t k = 0; k <= 256; ++k) {
    const fs::path cert = dir / uavIdentity(k) / "cert.pem";
    if (!fs::exists(cert)) break;
    auto prefix = authenticatedGuidPrefix(cert);
    if (!prefix) return prefix.error();
    out[k] = *prefix;
  }
  if (out.empty())
    return makeError("security", "no UAV identity (uav0/cert.pem) in " + dir.string());
  return out;
}

}  // namespace gs::protocol
