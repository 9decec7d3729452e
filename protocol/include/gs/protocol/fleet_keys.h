#pragma once
// The fleet's DDS Security material (issue 23): who may join the mission's DDS domain and what
// each participant may write, as the OMG DDS Security 1.1 builtin plugins (PKI-DH
// authentication, permissions access control, AES-GCM crypto) that Debian's Cyclone DDS ships
// expect it. `gsd keys init DIR --uavs N` writes it; `--security DIR` on gsd and uav-sim uses it.
//
// Layout of DIR (private keys 0600, DIR 0700):
//   identity_ca.pem, identity_ca_key.pem        signs every participant's identity certificate
//   permissions_ca.pem, permissions_ca_key.pem  signs the governance and permissions documents
//   governance.xml, governance.p7s              authenticated participants only, payloads
//                                               encrypted, submessages signed, join and
//                                               read/write access control on every topic
//   station/{cert,key,permissions}.pem|.p7s     gsd: subject CN=station,O=<fleet>
//   uav<k>/{cert,key,permissions}.pem|.p7s      UAV k: subject CN=uav<k>,O=<fleet>
// The .xml beside each .p7s is the unsigned document, for people to read.
//
// Permissions: the station publishes plans, mission state and clock ticks and reads the UAV
// topics; UAV k publishes hellos, frames, states and step acks and reads the station's topics —
// in the mission's partition only. DDS permissions cannot restrict a writer to one key (uav_id),
// so the station binds ids itself: an authenticated participant's GUID prefix is derived from
// its certificate's subject (DDS Security 1.1 §9.3.3: 0x80 | the first 47 bits of SHA-256 of
// the DER subject), so `authenticatedGuidPrefix(uav<k>/cert.pem)` is the only prefix whose
// hello for id k FleetRegistry admits.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include "gs/protocol/result.h"

namespace gs::protocol {

struct FleetKeysOptions {
  uint32_t uavs = 1;                          // identities uav0 .. uav<uavs−1>
  std::string fleet = "gs-fleet";             // the O= of every subject
  std::string partition = "*";                // DDS partition expression the permissions allow
  uint32_t domain_min = 0, domain_max = 230;  // DDS domain ids the documents cover
  int validity_days = 365;                    // certificates and permissions
};

// The identity names: "station" and "uav<k>".
std::string stationIdentity();
std::string uavIdentity(uint32_t uav_id);

// Creates DIR (must not exist, or be empty) and everything above. Errors name the step.
Status makeFleetKeys(const std::filesystem::path& dir, const FleetKeysOptions& options);

// The files one participant needs, checked to exist and be readable.
struct SecurityFiles {
  std::filesystem::path identity_ca, permissions_ca, governance;
  std::filesystem::path certificate, private_key, permissions;
};
Result<SecurityFiles> securityFiles(const std::filesystem::path& dir, const std::string& identity);

// The 6-byte GUID prefix (12 hex digits) Cyclone's authentication plugin gives a participant
// holding this certificate: what Batch::senders starts with for its samples.
Result<std::string> authenticatedGuidPrefix(const std::filesystem::path& certificate_pem);

// uav_id -> authenticatedGuidPrefix(DIR/uav<k>/cert.pem) for every UAV identity in DIR.
Result<std::map<uint32_t, std::string>> fleetGuidPrefixes(const std::filesystem::path& dir);

}  // namespace gs::protocol
