// The DDS network options of the fleet's binaries (gsd, uav-sim): --network, --interface,
// --peer and --no-multicast, declared once so that the two command lines cannot drift apart.
// Header-only; include it only where CLI11 is linked (the tools).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "gs/protocol/dds.h"

namespace gs::protocol {

struct DdsNetworkOptions {
  std::string network = "loopback";
  std::string interface;
  std::vector<std::string> peers;
  bool no_multicast = false;
};

// `peer_hint` says what a peer is, seen from this binary (e.g. "the UAVs' hosts").
inline void addDdsNetworkOptions(CLI::App& app, DdsNetworkOptions* options,
                                 const std::string& peer_hint) {
  app.add_option("--network", options->network,
                 "DDS network: loopback (default), lan, or env ($CYCLONEDDS_URI)")
      ->check(CLI::IsMember({"loopback", "lan", "env"}));
  app.add_option("--interface", options->interface,
                 "--network lan: the network interface (name or address; default: automatic)");
  app.add_option("--peer", options->peers,
                 "--network lan: a unicast discovery peer, e.g. " + peer_hint + " (repeatable)");
  app.add_flag("--no-multicast", options->no_multicast,
               "--network lan: no multicast discovery (then give " + peer_hint + " with --peer)");
}

// Sets the network fields of `dds`. Error (field "network") when --interface, --peer or
// --no-multicast come without --network lan, where they would silently do nothing.
inline Status applyDdsNetworkOptions(const DdsNetworkOptions& options, DdsConfig* dds) {
  auto network = ddsNetworkFromString(options.network);
  if (!network) return network.error();
  if (*network != DdsNetwork::kLan &&
      (!options.interface.empty() || !options.peers.empty() || options.no_multicast)) {
    return makeError("network", "--interface, --peer and --no-multicast need --network lan");
  }
  dds->network = *network;
  dds->network_interface = options.interface;
  dds->peers = options.peers;
  dds->lan_multicast = !options.no_multicast;
  return std::nullopt;
}

}  // namespace gs::protocol
