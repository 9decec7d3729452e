// Issue 22, item 6: the station and its fleet on two hosts of a lossy LAN. gsd runs in one
// network namespace, the two UAVs of box_small.yaml in another, joined by a veth pair
// (10.77.0.1/24 and 10.77.0.2/24), both with `--network lan`; an nftables rule in the UAVs'
// namespace drops 10 % of the packets in each direction at random (this kernel has no netem).
// The mission must still end truthfully: complete, with the coverage and completion figures of
// an undisturbed loopback run of the same scenario and seed, flown in the same test, and the
// rule's counters must show that packets were really dropped.
//
// Needs root (or CAP_NET_ADMIN and CAP_SYS_ADMIN), iproute2 and nftables; skips otherwise.
#include <gtest/gtest.h>
#include <signal.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "process.h"

namespace gs::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kBox = (sourceDir() / "sim_clients/scenarios/box_small.yaml").string();
constexpr const char* kNsPrefix = "gschaos-";
constexpr const char* kStationAddr = "10.77.0.1";
constexpr const char* kUavAddr = "10.77.0.2";

// The full path of a tool on PATH or in the sbin directories, or "".
std::string findTool(const std::string& name) {
  std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  path += ":/usr/sbin:/sbin:/usr/bin:/bin";
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path p = fs::path(dir) / name;
    if (::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return "";
}

struct Output {
  int rc = -1;
  std::string text;  // stdout and stderr
};

// Runs `args` (no shell metacharacters: every word is quoted) and returns its exit code and
// output.
Output run(const std::vector<std::string>& args) {
  std::string cmd;
  for (const auto& a : args) cmd += "'" + a + "' ";
  cmd += "2>&1";
  Output out;
  FILE* f = ::popen(cmd.c_str(), "r");
  if (!f) return out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.text.append(buf, n);
  const int st = ::pclose(f);
  out.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

// Two namespaces joined by a veth pair, deleted (with everything in them) on destruction.
class LossyLan {
 public:
  LossyLan()
      : ip_(findTool("ip")),
        nft_(findTool("nft")),
        station_ns_(kNsPrefix + std::to_string(::getpid()) + "-gs"),
        uav_ns_(kNsPrefix + std::to_string(::getpid()) + "-uav"),
        station_if_("gsv" + std::to_string(::getpid()) + "g"),
        uav_if_("gsv" + std::to_string(::getpid()) + "u") {}
  LossyLan(const LossyLan&) = delete;
  LossyLan& operator=(const LossyLan&) = delete;
  ~LossyLan() {
    for (const auto& ns : created_) run({ip_, "netns", "del", ns});
  }

  // Why the namespaces cannot be made here ("" when they can): the reason to skip.
  std::string cannotRun() const {
    if (ip_.empty()) return "iproute2's `ip` not found";
    if (nft_.empty()) {
      return "`nft` not found: install nftables (apt-get install nftables; "
             "scripts/install-deps.sh does)";
    }
    return "";
  }

  // Creates the namespaces, the veth pair and the loss rules. Returns "" or what failed: a
  // failure of the first step (no privilege) is a reason to skip, later ones are errors.
  std::string setUp(bool* privileged) {
    *privileged = false;
    removeStale();
    if (auto r = run({ip_, "netns", "add", station_ns_}); r.rc != 0) {
      return "cannot create a network namespace (needs root or CAP_NET_ADMIN + CAP_SYS_ADMIN): " +
             r.text;
    }
    created_.push_back(station_ns_);
    *privileged = true;
    const std::vector<std::vector<std::string>> steps = {
        {ip_, "netns", "add", uav_ns_},
        {ip_, "link", "add", station_if_, "type", "veth", "peer", "name", uav_if_},
        {ip_, "link", "set", station_if_, "netns", station_ns_},
        {ip_, "link", "set", uav_if_, "netns", uav_ns_},
        {ip_, "-n", station_ns_, "addr", "add", std::string(kStationAddr) + "/24", "dev",
         station_if_},
        {ip_, "-n", uav_ns_, "addr", "add", std::string(kUavAddr) + "/24", "dev", uav_if_},
        {ip_, "-n", station_ns_, "link", "set", "lo", "up"},
        {ip_, "-n", uav_ns_, "link", "set", "lo", "up"},
        {ip_, "-n", station_ns_, "link", "set", station_if_, "up"},
        {ip_, "-n", uav_ns_, "link", "set", uav_if_, "up"},
    };
    for (const auto& s : steps) {
      const auto r = run(s);
      if (s[1] == "netns" && r.rc == 0) created_.push_back(s[3]);
      if (r.rc != 0) return joined(s) + ": " + r.text;
    }
    // In the UAVs' namespace: count multicast sent, drop 10 % of what goes in or out over
    // the veth (loopback traffic stays whole), and count what was dropped.
    const std::vector<std::vector<std::string>> rules = {
        {"add", "table", "inet", "gsloss"},
        {"add", "chain", "inet", "gsloss", "in",
         "{ type filter hook input priority 0 ; policy accept ; }"},
        {"add", "chain", "inet", "gsloss", "out",
         "{ type filter hook output priority 0 ; policy accept ; }"},
        {"add", "rule", "inet", "gsloss", "out", "oifname", uav_if_, "ip", "daddr", "224.0.0.0/4",
         "counter", "comment", "\"mcast-out\""},
        {"add", "rule", "inet", "gsloss", "in", "iifname", uav_if_, "numgen", "random", "mod",
         "100", "<", "10", "counter", "drop", "comment", "\"loss-in\""},
        {"add", "rule", "inet", "gsloss", "out", "oifname", uav_if_, "numgen", "random", "mod",
         "100", "<", "10", "counter", "drop", "comment", "\"loss-out\""},
    };
    for (const auto& rule : rules) {
      std::vector<std::string> args = {ip_, "netns", "exec", uav_ns_, nft_};
      args.insert(args.end(), rule.begin(), rule.end());
      if (auto r = run(args); r.rc != 0) return joined(args) + ": " + r.text;
    }
    // The link carries packets (when ping exists; the loss rule may eat a few).
    if (const std::string ping = findTool("ping"); !ping.empty()) {
      Output r;
      for (int i = 0; i < 5 && r.rc != 0; ++i) {
        r = run({ip_, "netns", "exec", station_ns_, ping, "-c", "1", "-W", "1", kUavAddr});
      }
      if (r.rc != 0) return "the veth link carries no ping: " + r.text;
    }
    return "";
  }

  // `cmd` run inside the station's or the UAVs' namespace.
  std::vector<std::string> inStation(std::vector<std::string> cmd) const {
    return in(station_ns_, std::move(cmd));
  }
  std::vector<std::string> inUavs(std::vector<std::string> cmd) const {
    return in(uav_ns_, std::move(cmd));
  }

  // The packet counters of the UAV namespace's rules, by comment (-1: not found).
  std::map<std::string, long> counters() const {
    std::map<std::string, long> c = {{"loss-in", -1}, {"loss-out", -1}, {"mcast-out", -1}};
    const auto r =
        run({ip_, "netns", "exec", uav_ns_, nft_, "-j", "list", "table", "inet", "gsloss"});
    const json j = json::parse(r.text, nullptr, false);
    if (j.is_discarded()) return c;
    for (const auto& item : j.value("nftables", json::array())) {
      if (!item.contains("rule")) continue;
      const auto& rule = item["rule"];
      const std::string name = rule.value("comment", "");
      for (const auto& e : rule.value("expr", json::array())) {
        if (e.contains("counter") && c.count(name)) c[name] = e["counter"].value("packets", -1L);
      }
    }
    return c;
  }

  const std::string& stationIf() const { return station_if_; }
  const std::string& uavIf() const { return uav_if_; }

 private:
  std::vector<std::string> in(const std::string& ns, std::vector<std::string> cmd) const {
    std::vector<std::string> args = {ip_, "netns", "exec", ns};
    args.insert(args.end(), cmd.begin(), cmd.end());
    return args;
  }
  static std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& a : v) s += (s.empty() ? "" : " ") + a;
    return s;
  }
  // Namespaces left by an earlier run of this test that was killed before its teardown.
  void removeStale() const {
    std::stringstream ss(run({ip_, "netns", "list"}).text);
    std::string line;
    while (std::getline(ss, line)) {
      const std::string name = line.substr(0, line.find(' '));
      if (name.rfind(kNsPrefix, 0) != 0) continue;
      const pid_t pid = std::atoi(name.c_str() + std::string(kNsPrefix).size());
      if (pid > 0 && ::kill(pid, 0) != 0 && errno == ESRCH) run({ip_, "netns", "del", name});
    }
  }

  std::string ip_, nft_, station_ns_, uav_ns_, station_if_, uav_if_;
  std::vector<std::string> created_;
};

struct Flight {
  int gsd_rc = INT32_MIN;
  int eval_rc = INT32_MIN;
  json metrics;
  std::string gsd_log;
  double wall_s = 0;
};

// Flies box_small with 2 UAVs, lockstep, seed 1 (gsd and uav-sim as `mission run` starts
// them), then evaluates the outputs with `mission eval`. `station` and `uav` wrap a command
// line (e.g. into `ip netns exec`); `*_net` are the DDS network arguments.
Flight fly(const fs::path& dir,
           const std::function<std::vector<std::string>(std::vector<std::string>)>& station,
           const std::function<std::vector<std::string>(std::vector<std::string>)>& uav,
           const std::vector<std::string>& station_net, const std::vector<std::string>& uav_net) {
  const uint32_t domain = testDomain(static_cast<uint32_t>(station_net.size()));
  const std::string partition = "net-" + std::to_string(::getpid()) + "-" + dir.filename().string();
  const fs::path out = dir / "out";
  fs::create_directories(dir);
  std::vector<std::string> g = {(binDir() / "gsd").string(),
                                "--config",
                                kBox,
                                "--uavs",
                                "2",
                                "--seed",
                                "1",
                                "--domain",
                                std::to_string(domain),
                                "--partition",
                                partition,
                                "--no-http",
                                "--out",
                                out.string()};
  g.insert(g.end(), station_net.begin(), station_net.end());
  Flight f;
  const auto t0 = std::chrono::steady_clock::now();
  Process gsd;
  if (!gsd.start(station(g), dir / "gsd.log")) return f;
  std::array<Process, 2> uavs;
  for (int i = 0; i < 2; ++i) {
    std::vector<std::string> u = {(binDir() / "uav-sim").string(),
                                  "--id",
                                  std::to_string(i),
                                  "--scenario",
                                  kBox,
                                  "--seed",
                                  "1",
                                  "--domain",
                                  std::to_string(domain),
                                  "--partition",
                                  partition};
    u.insert(u.end(), uav_net.begin(), uav_net.end());
    if (!uavs[i].start(uav(u), dir / ("uav" + std::to_string(i) + ".log"))) return f;
  }
  f.gsd_rc = gsd.wait(300s);
  f.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (auto& u : uavs) u.wait(30s);
  f.gsd_log = gsd.log();
  f.eval_rc = run({(binDir() / "mission").string(), "eval", "--scenario", kBox, "--out",
                   out.string(), "--seed", "1"})
                  .rc;
  f.metrics = json::parse(readFile(out / "metrics.json"), nullptr, false);
  return f;
}

std::vector<std::string> asIs(std::vector<std::string> cmd) { return cmd; }

class ChaosNetwork : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const std::string why = lan_.cannotRun(); !why.empty()) GTEST_SKIP() << why;
    bool privileged = false;
    const std::string err = lan_.setUp(&privileged);
    if (!privileged) GTEST_SKIP() << err;
    ASSERT_EQ(err, "") << "setting up the namespaces failed";
  }

  // The undisturbed loopback run, then the lossy LAN run with these network arguments.
  void flyAndCompare(const std::string& name, const std::vector<std::string>& station_net,
                     const std::vector<std::string>& uav_net, bool expect_multicast) {
    const fs::path dir = tempDir("chaos_net_" + name);
    const Flight base = fly(dir / "loopback", asIs, asIs, {}, {});
    ASSERT_EQ(base.gsd_rc, 0) << "gsd exit (INT32_MIN: did not start or timed out)\n"
                              << base.gsd_log;
    ASSERT_FALSE(base.metrics.is_discarded());
    ASSERT_EQ(base.metrics.value("state", ""), "complete") << base.metrics.dump();
    ASSERT_TRUE(base.metrics.contains("coverage_pct")) << "mission eval failed";

    const Flight lossy = fly(
        dir / "lan", [&](std::vector<std::string> c) { return lan_.inStation(std::move(c)); },
        [&](std::vector<std::string> c) { return lan_.inUavs(std::move(c)); }, station_net,
        uav_net);
    const auto c = lan_.counters();
    std::cout << "lossy LAN (" << name << "): " << lossy.wall_s << " s wall (loopback "
              << base.wall_s << " s); dropped " << c.at("loss-out") << " packets UAVs -> gsd, "
              << c.at("loss-in") << " gsd -> UAVs; " << c.at("mcast-out")
              << " multicast packets sent by the UAVs" << std::endl;
    ASSERT_EQ(lossy.gsd_rc, 0) << "gsd exit (INT32_MIN: did not start or timed out)\n"
                               << lossy.gsd_log;
    const json& m = lossy.metrics;
    ASSERT_FALSE(m.is_discarded());
    EXPECT_EQ(lossy.eval_rc, 0) << m.dump();
    EXPECT_EQ(m.value("state", ""), "complete") << m.dump();
    EXPECT_EQ(m.value("completed", false), true);
    EXPECT_EQ(m.value("end_reason", "").rfind("no reachable ISE left", 0), 0u) << m.dump();
    EXPECT_EQ(m.value("ises_remaining", -1), 0);
    EXPECT_EQ(m.value("surface_crossings", -1), 0) << m.dump();
    EXPECT_EQ(m.value("frames_rejected", -1), 0);
    // The same mission as without loss: lockstep makes it deterministic, so the figures of the
    // undisturbed run are the spread; a little room for a frame integrated a step later.
    const double cov = m.value("coverage_pct", 0.0), base_cov = base.metrics["coverage_pct"];
    EXPECT_NEAR(cov, base_cov, 0.5) << m.dump();
    const double t = m.value("completion_time_s", 0.0), base_t = base.metrics["completion_time_s"];
    EXPECT_NEAR(t, base_t, 0.1 * base_t);
    const int frames = m.value("frames", 0), base_frames = base.metrics["frames"];
    EXPECT_NEAR(frames, base_frames, 0.1 * base_frames);
    std::cout << "coverage " << cov << " % (loopback " << base_cov << " %), completion " << t
              << " s (" << base_t << " s), frames " << frames << " (" << base_frames << ")"
              << std::endl;
    // The loss was real, both ways, and the traffic went over the veth.
    EXPECT_GT(c.at("loss-out"), 0) << "no packet from the UAVs was dropped";
    EXPECT_GT(c.at("loss-in"), 0) << "no packet to the UAVs was dropped";
    if (expect_multicast) {
      EXPECT_GT(c.at("mcast-out"), 0) << "multicast discovery sent nothing";
    } else {
      EXPECT_EQ(c.at("mcast-out"), 0) << "--no-multicast still sent multicast";
    }
    if (!HasFailure()) fs::remove_all(dir);
  }

  LossyLan lan_;
};

TEST_F(ChaosNetwork, TenPercentLossWithMulticastDiscoveryCompletesAsUndisturbed) {
  flyAndCompare("multicast", {"--network", "lan"}, {"--network", "lan"}, true);
}

TEST_F(ChaosNetwork, TenPercentLossWithUnicastPeersOnlyCompletesAsUndisturbed) {
  flyAndCompare(
      "unicast",
      {"--network", "lan", "--interface", lan_.stationIf(), "--peer", kUavAddr, "--no-multicast"},
      {"--network", "lan", "--interface", lan_.uavIf(), "--peer", kStationAddr, "--no-multicast"},
      false);
}

}  // namespace
}  // namespace gs::testing
