#include <unistd.h>

#include <cctype>
#include <string>

#include "gs/protocol/dds.h"

namespace gs::protocol {
namespace {

bool plainHost(const std::string& s) {
  if (s.empty() || s.size() > 253) return false;
  for (char c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != ':' &&
        c != '_') {
      return false;
    }
  }
  return true;
}

// An address has only digits, dots, colons (IPv6) or hex digits; anything else is a name.
bool looksLikeAddress(const std::string& s) {
  bool has_sep = false;
  for (char c : s) {
    if (c == '.' || c == ':') {
      has_sep = true;
    } else if (!std::isxdigit(static_cast<unsigned char>(c))) {
      return false;
    }
  }
  return has_sep;
}

}  // namespace

Status validateDdsConfig(const DdsConfig& config) {
  if (config.domain_id > kMaxDomainId) {
    return makeError("domain_id", "domain id " + std::to_string(config.domain_id) +
                                      " above the maximum " + std::to_string(kMaxDomainId));
  }
  if (!config.network_interface.empty() && !plainHost(config.network_interface)) {
    return makeError("network_interface",
                     "not an interface name or address: '" + config.network_interface + "'");
  }
  for (size_t i = 0; i < config.peers.size(); ++i) {
    if (!plainHost(config.peers[i])) {
      return makeError("peers[" + std::to_string(i) + "]",
                       "not a host name or address: '" + config.peers[i] + "'");
    }
  }
  if (config.max_participants == 0 || config.max_participants > 100) {
    return makeError("max_participants", "must be within 1..100");
  }
  if (config.liveliness_lease.count() <= 0) {
    return makeError("liveliness_lease", "must be > 0 ms");
  }
  if (config.write_blocking.count() < 0) return makeError("write_blocking", "must be >= 0 ms");
  return std::nullopt;
}

std::string cycloneConfigXml(const DdsConfig& config) {
  if (config.network == DdsNetwork::kEnvironment) return "";
  const bool loopback = config.network == DdsNetwork::kLoopback;
  std::string interfaces;
  if (loopback) {
    interfaces = R"(<NetworkInterface address="127.0.0.1"/>)";
  } else if (config.network_interface.empty()) {
    interfaces = R"(<NetworkInterface autodetermine="true"/>)";
  } else {
    const char* attr = looksLikeAddress(config.network_interface) ? "address" : "name";
    interfaces =
        std::string("<NetworkInterface ") + attr + "=\"" + config.network_interface + "\"/>";
  }
  std::string peers;
  if (loopback) {
    peers = R"(<Peer address="127.0.0.1"/>)";
  } else {
    for (const std::string& p : config.peers) peers += "<Peer address=\"" + p + "\"/>";
  }
  const bool multicast = !loopback && config.lan_multicast;
  // Unicast discovery probes one port pair per participant index on every peer, so the
  // index range bounds how many participants (gsd + UAVs + tools) one host can run.
  std::string xml = R"(<CycloneDDS xmlns="https://cdds.io/config"><Domain id="any">)";
  xml += "<General><Interfaces>" + interfaces + "</Interfaces>";
  xml += std::string("<AllowMulticast>") + (multicast ? "true" : "false") + "</AllowMulticast>";
  xml += "</General><Discovery><ParticipantIndex>auto</ParticipantIndex>";
  xml += "<MaxAutoParticipantIndex>" + std::to_string(config.max_participants - 1) +
         "</MaxAutoParticipantIndex>";
  if (!peers.empty()) xml += "<Peers>" + peers + "</Peers>";
  xml += "</Discovery>";
  // Depth frames are ~650 kB: let a writer keep a few unacknowledged before it blocks.
  const uint64_t max_sample = config.max_sample_bytes > 0
                                  ? config.max_sample_bytes
                                  : config.limits.max_image_pixels * 2 + (64u << 10);
  xml += "<Internal><Watermarks><WhcHigh>8MB</WhcHigh></Watermarks>";
  xml += "<MaxSampleSize>" + std::to_string(max_sample) + "B</MaxSampleSize></Internal>";
  xml += "</Domain></CycloneDDS>";
  return xml;
}

Result<DdsNetwork> ddsNetworkFromString(const std::string& name) {
  if (name == "loopback") return DdsNetwork::kLoopback;
  if (name == "lan") return DdsNetwork::kLan;
  if (name == "env") return DdsNetwork::kEnvironment;
  return makeError("network", "unknown DDS network '" + name + "' (loopback, lan, env)");
}

const char* toString(DdsNetwork network) {
  switch (network) {
    case DdsNetwork::kLoopback:
      return "loopback";
    case DdsNetwork::kLan:
      return "lan";
    case DdsNetwork::kEnvironment:
      return "env";
  }
  return "unknown";
}

uint32_t domainIdFromPid() { return 1 + static_cast<uint32_t>(getpid()) % kMaxDomainId; }

}  // namespace gs::protocol
