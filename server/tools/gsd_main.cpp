// gsd: the ground-station daemon. Owns the TSDF map and the planner, talks to the UAVs over
// Cyclone DDS and to people and tools over REST / server-sent events.
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "gs/protocol/fleet_keys.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <pthread.h>
#include <signal.h>
#include <atomic>
#include <cctype>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <thread>

#include "gs/protocol/dds.h"
#include "gs/protocol/dds_cli.h"
#include "gs/protocol/scenario.h"
#include "gs/server/dds_bridge.h"
#include "gs/server/http_api.h"
#include "gs/server/mission.h"
#include "gs/server/planning_step.h"
#include "gs/server/ros2_bridge.h"

namespace {

std::atomic<bool> g_signalled{false};

// SIGINT / SIGTERM stop the mission (it then writes its outputs). They are blocked in every
// thread and taken here with sigtimedwait, so stopping runs as ordinary code: a handler may
// not take the mission's locks.
class SignalWatcher {
 public:
  SignalWatcher() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set_, nullptr);  // before any other thread exists
  }
  void watch(gs::server::Mission* mission) {
    thread_ = std::thread([this, mission] {
      const timespec tick{0, 200'000'000};
      while (!done_) {
        const int sig = sigtimedwait(&set_, nullptr, &tick);
        if (sig != SIGINT && sig != SIGTERM) continue;
        g_signalled = true;
        mission->requestStop(sig == SIGINT ? "stopped by SIGINT" : "stopped by SIGTERM");
      }
    });
  }
  void stop() {
    done_ = true;
    if (thread_.joinable()) thread_.join();
  }
  ~SignalWatcher() { stop(); }

 private:
  sigset_t set_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

std::string randomToken() {
  std::random_device rd;
  std::string t;
  const char* hex = "0123456789abcdef";
  for (int i = 0; i < 32; ++i) t += hex[rd() % 16];
  return t;
}

// Writes `token` to `path` readable by its owner only, atomically: a temporary file created
// with mode 0600 (never wider, whatever the umask), then renamed over `path`.
bool writeTokenFile(const std::string& path, const std::string& token, std::string* error) {
  std::string tmp = path + ".XXXXXX";
  const int fd = ::mkstemp(tmp.data());  // O_CREAT | O_EXCL, mode 0600
  if (fd < 0) {
    *error = std::string("cannot create ") + tmp + ": " + std::strerror(errno);
    return false;
  }
  const std::string line = token + "\n";
  const bool ok = ::fchmod(fd, S_IRUSR | S_IWUSR) == 0 &&
                  ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size()) &&
                  ::fsync(fd) == 0;
  ::close(fd);
  if (!ok || ::rename(tmp.c_str(), path.c_str()) != 0) {
    *error = std::string("cannot write ") + path + ": " + std::strerror(errno);
    ::unlink(tmp.c_str());
    return false;
  }
  return true;
}

// Reads the token from a file only its owner can read (the first line, without trailing
// whitespace), so it never appears on a command line.
bool readTokenFile(const std::string& path, std::string* token, std::string* error) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    *error = "cannot open " + path + ": " + std::strerror(errno);
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    *error = path + " is not a regular file";
    return false;
  }
  if (st.st_mode & (S_IRWXG | S_IRWXO)) {
    ::close(fd);
    *error = path + " is readable by others (chmod 600 it)";
    return false;
  }
  std::string text(4096, '\0');
  const ssize_t n = ::read(fd, text.data(), text.size());
  ::close(fd);
  if (n < 0) {
    *error = "cannot read " + path;
    return false;
  }
  text.resize(static_cast<size_t>(n));
  text = text.substr(0, text.find('\n'));
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  if (text.empty()) {
    *error = path + " holds no token";
    return false;
  }
  *token = text;
  return true;
}

bool parseHostPort(const std::string& s, std::string* host, int* port) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos) return false;
  *host = s.substr(0, colon);
  try {
    *port = std::stoi(s.substr(colon + 1));
  } catch (const std::exception&) {
    return false;
  }
  return !host->empty() && *port >= 0 && *port <= 65535;
}

}  // namespace

// `gsd keys init DIR --uavs N`: the fleet's DDS Security material (gs/protocol/fleet_keys.h).
int keysMain(int argc, char** argv) {
  CLI::App app{
      "gsd keys init — make a fleet's DDS Security keys (CAs, certificates, signed "
      "governance and permissions)"};
  auto* init = app.add_subcommand("init", "Create DIR with a new fleet's keys")->required();
  std::string dir;
  gs::protocol::FleetKeysOptions o;
  init->add_option("dir", dir, "Directory to create (must not exist or be empty)")->required();
  init->add_option("--uavs", o.uavs, "UAV identities uav0 .. uav<N-1>")
      ->required()
      ->check(CLI::Range(1, 256));
  init->add_option("--partition", o.partition,
                   "DDS partition (expression) the permissions allow; as given to gsd --partition")
      ->capture_default_str();
  init->add_option("--fleet", o.fleet, "Organisation (O=) of every certificate subject")
      ->capture_default_str();
  init->add_option("--days", o.validity_days, "Validity of certificates and permissions")
      ->capture_default_str()
      ->check(CLI::Range(1, 3650));
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);
  if (auto e = gs::protocol::makeFleetKeys(dir, o)) {
    std::cerr << "gsd keys init: " << e->message() << "\n";
    return 2;
  }
  std::cout << "gsd: fleet keys for the station and " << o.uavs << " UAVs in " << dir
            << " (keep *_key.pem private; give uav<k>/ and the CA certificates to UAV k)\n";
  return 0;
}

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "keys") return keysMain(argc - 1, argv + 1);
  CLI::App app{"gsd — ground station for multi-UAV surface reconstruction (TSDF + TSGA)"};
  std::string config_path, http = "127.0.0.1:8080", token, out_dir, planner = "",
                           log_level = "info";
  std::string partition, static_dir, token_file, token_from, security_dir;
  uint32_t domain = 0;
  int uavs = 0;
  uint64_t seed = 1;
  bool free_running = false, charge_planning = false, no_http = false;
  double time_scale = 10.0, step = 0.2, lost_timeout = 10.0, start_timeout = 120.0, linger = 0.0;
  double rejoin_timeout = 30.0;
  bool resume = false, no_journal = false;
  std::string journal_fsync = "group";
  int threads = 2;
  app.add_option("--config", config_path, "Mission / scenario YAML (see sim_clients/scenarios)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--http", http, "REST / SSE address host:port (port 0 = any free port)")
      ->capture_default_str();
  app.add_flag("--no-http", no_http, "Do not serve REST");
  app.add_option("--domain", domain, "DDS domain id (0..230)")->capture_default_str();
  app.add_option("--partition", partition, "DDS partition isolating this mission's traffic");
  gs::protocol::DdsNetworkOptions net;
  gs::protocol::addDdsNetworkOptions(app, &net, "the UAVs' hosts");
  app.add_option("--security", security_dir,
                 "DDS Security: the fleet's key directory (`gsd keys init`); only UAVs with "
                 "its certificates may join, each only as its own id")
      ->check(CLI::ExistingDirectory);
  bool ros2 = false;
  std::string ros2_ns;
  int ros2_uavs = -1;
  app.add_flag("--ros2", ros2,
               "Also speak ROS 2 on the wire (rt/ topics, ROS 2 types and QoS; README: ROS 2)");
  app.add_option("--ros2-namespace", ros2_ns, "Prefix of the station's ROS 2 topics, e.g. site1");
  app.add_option("--ros2-uavs", ros2_uavs,
                 "ROS 2 UAVs listened for, uav0..uav<N-1> (default: the expected fleet with "
                 "--free-running, 0 in lockstep)")
      ->check(CLI::Range(0, 256));
  app.add_option("--out", out_dir, "Directory for mesh.ply, metrics.json, paths.csv, map.gsmap");
  double mesh_every = 0.0;
  app.add_option("--mesh-every", mesh_every,
                 "Also write the mesh so far to OUT/meshes/ every this many sim seconds (0: off)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  auto* token_opt = app.add_option(
      "--token", token,
      "Bearer token for REST writes (default: random, printed once; visible in ps: prefer "
      "--token-from)");
  app.add_option("--token-from", token_from,
                 "Read the bearer token from this file (first line; must be mode 600)")
      ->excludes(token_opt);
  app.add_option("--token-file", token_file,
                 "Write the bearer token to this file (created mode 600)");
  app.add_option("--uavs", uavs, "Expected fleet size (default: the scenario's UAV count)");
  app.add_option("--planner", planner, "tsga or nnb (default: the scenario's)")
      ->check(CLI::IsMember({"tsga", "nnb"}));
  app.add_option("--seed", seed, "Seed of every random choice (roadmap, TSP restarts)")
      ->capture_default_str();
  app.add_flag("--free-running", free_running,
               "Sim time follows the wall clock (times --time-scale) instead of lockstep");
  app.add_option("--time-scale", time_scale, "Free-running: sim seconds per wall second")
      ->capture_default_str();
  app.add_option("--step", step, "Sim seconds per clock tick")->capture_default_str();
  app.add_flag("--charge-planning-time", charge_planning,
               "UAVs hover for the planner's wall time (machine-dependent; off by default)");
  app.add_option("--rejoin-timeout", rejoin_timeout,
                 "Wall seconds to wait for a UAV to (re)join when none is live, then abort "
                 "(fleet lost)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  app.add_flag("--resume", resume,
               "Continue the mission whose journal and checkpoint are in --out (after a crash)");
  double checkpoint_every = 60.0;
  app.add_option("--checkpoint-every", checkpoint_every,
                 "Sim seconds between map checkpoints and output refreshes (0: never; a resume "
                 "then replays the whole journal)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  app.add_flag("--no-journal", no_journal, "Do not journal frames (no crash safety)");
  app.add_option("--journal-fsync", journal_fsync,
                 "never (survives a gsd crash, not a power loss), every (each frame), group")
      ->capture_default_str()
      ->check(CLI::IsMember({"never", "every", "group"}));
  app.add_option("--lost-timeout", lost_timeout,
                 "Lockstep: wall seconds a UAV may hold up a step before it is lost")
      ->capture_default_str();
  app.add_option("--start-timeout", start_timeout, "Wall seconds to wait for the fleet")
      ->capture_default_str();
  double lease = 3.0;
  app.add_option("--liveliness-lease", lease,
                 "DDS liveliness lease of UAV state, s (uav-sim must use the same)")
      ->capture_default_str();
  app.add_option("--linger", linger, "Keep serving REST this many seconds after the mission ends")
      ->capture_default_str();
  app.add_option("--threads", threads, "Threads for integration and planning")
      ->capture_default_str();
  app.add_option("--static-dir", static_dir,
                 "Dashboard files to serve at / (default: built-in path)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[gsd %H:%M:%S.%e %^%l%$] %v");

  auto scenario = gs::protocol::loadScenario(config_path);
  if (!scenario.ok()) {
    spdlog::error("scenario: {}", scenario.error().message());
    return 2;
  }
  gs::server::MissionConfig mc;
  mc.scenario = *scenario;
  mc.expected_uavs = uavs > 0 ? uavs : std::max<int>(1, static_cast<int>(scenario->uavs.size()));
  mc.planner = planner.empty() ? scenario->planner.algorithm : planner;
  mc.seed = seed;
  mc.clock = free_running ? gs::server::ClockMode::kFreeRunning : gs::server::ClockMode::kLockstep;
  mc.time_scale = time_scale;
  mc.step_s = step;
  mc.charge_planning_time = charge_planning;
  mc.lost_timeout_s = lost_timeout;
  mc.rejoin_timeout_s = rejoin_timeout;
  mc.journal = !no_journal;
  mc.resume = resume;
  mc.checkpoint_every_s = checkpoint_every;
  mc.journal_fsync = journal_fsync == "never" ? 0 : journal_fsync == "every" ? 1 : 2;
  if (resume && out_dir.empty()) {
    spdlog::error("--resume needs --out (the directory of the mission to continue)");
    return 2;
  }
  mc.start_timeout_s = start_timeout;
  mc.integration_threads = threads;
  mc.planner_threads = threads;
  mc.out_dir = out_dir;
  mc.mesh_every_s = mesh_every;
  if (step <= 0 || time_scale <= 0) {
    spdlog::error("--step and --time-scale must be > 0");
    return 2;
  }

  gs::protocol::DdsConfig dds;
  dds.domain_id = domain;
  dds.partition = partition;
  if (!(lease > 0.05 && lease < 3600)) {
    spdlog::error("--liveliness-lease must be in (0.05, 3600) s");
    return 2;
  }
  dds.liveliness_lease = std::chrono::milliseconds(static_cast<int64_t>(lease * 1000));
  if (auto e = gs::protocol::applyDdsNetworkOptions(net, &dds)) {
    spdlog::error("{}", e->reason);
    return 2;
  }
  if (auto e = gs::protocol::validateDdsConfig(dds)) {
    spdlog::error("DDS: {}", e->message());
    return 2;
  }
  if (!security_dir.empty()) {
    dds.security_dir = security_dir;
    dds.security_identity = gs::protocol::stationIdentity();
    auto prefixes = gs::protocol::fleetGuidPrefixes(security_dir);
    if (!prefixes) {
      spdlog::error("--security: {}", prefixes.error().message());
      return 2;
    }
    if (prefixes->size() < static_cast<size_t>(mc.expected_uavs)) {
      spdlog::error("--security: {} has {} UAV identities, the mission expects {}", security_dir,
                    prefixes->size(), mc.expected_uavs);
      return 2;
    }
    mc.fleet_identities = std::move(*prefixes);
    spdlog::info("DDS Security on: fleet keys {}, {} UAV identities", security_dir,
                 mc.fleet_identities.size());
  }

  if (auto e = gs::server::validatePlannerConfig(mc)) {
    spdlog::error("{}", e->message());
    return 2;
  }
  SignalWatcher signals;  // first: every thread below inherits the blocked signals
  gs::server::EventBus events;
  gs::server::Mission mission(mc, &events);
  signals.watch(&mission);
  if (auto e = mission.openJournal()) {
    spdlog::error("journal: {}", e->message());
    return 2;
  }
  // Stops watching before the mission goes (destroyed in reverse order, on every return).
  struct StopWatching {
    SignalWatcher& w;
    ~StopWatching() { w.stop(); }
  } stop_watching{signals};

  auto bridge = gs::server::DdsBridge::create(dds, &mission);
  if (!bridge.ok()) {
    spdlog::error("DDS: {}", bridge.error().message());
    return 1;
  }
  mission.setFleetLink(bridge->get());
  (*bridge)->start();
  std::unique_ptr<gs::server::Ros2Bridge> ros2_bridge;
  if (ros2) {
    gs::server::Ros2BridgeConfig rc;
    rc.ns = ros2_ns;
    // ROS 2 UAVs fly in real time and never acknowledge a lockstep step.
    rc.uavs = static_cast<uint32_t>(ros2_uavs >= 0 ? ros2_uavs
                                    : free_running ? mc.expected_uavs
                                                   : 0);
    if (rc.uavs > 0 && !free_running) {
      spdlog::error(
          "--ros2-uavs {}: ROS 2 UAVs fly in real time, they need --free-running "
          "(in lockstep, --ros2 serves ROS 2 tools only)",
          rc.uavs);
      return 2;
    }
    rc.mounting = gs::protocol::scenarioCamera(mc.scenario);
    auto rb = gs::server::Ros2Bridge::create((*bridge)->participant(), rc, &mission, bridge->get());
    if (!rb.ok()) {
      spdlog::error("ROS 2: {}", rb.error().message());
      return 2;
    }
    ros2_bridge = std::move(rb).value();
    mission.setFleetLink(ros2_bridge.get());
    ros2_bridge->start();
    spdlog::info("ROS 2 on the wire: topics under rt/{}, {} ROS 2 UAVs listened for", rc.ns,
                 rc.uavs);
  }

  std::unique_ptr<gs::server::HttpApi> api;
  if (!no_http) {
    gs::server::HttpConfig hc;
    if (!parseHostPort(http, &hc.host, &hc.port)) {
      spdlog::error("--http: expected host:port, got '{}'", http);
      return 2;
    }
    std::string err;
    if (!token_from.empty() && !readTokenFile(token_from, &token, &err)) {
      spdlog::error("--token-from: {}", err);
      return 2;
    }
    hc.token = token.empty() ? randomToken() : token;
    hc.static_dir = static_dir.empty() ? std::string(GS_DEFAULT_STATIC_DIR) : static_dir;
    if (!token_file.empty() && !writeTokenFile(token_file, hc.token, &err)) {
      spdlog::error("--token-file: {}", err);
      return 2;
    }
    if (token.empty() && token_file.empty())
      std::cout << "gsd: REST token " << hc.token << std::endl;
    api = std::make_unique<gs::server::HttpApi>(hc, &mission, &events);
    if (!api->start(&err)) {
      spdlog::error("http: {}", err);
      return 1;
    }
    spdlog::info("REST on http://{}:{}/api/v1/ (dashboard at /)", hc.host, api->port());
    std::cout << "gsd: listening on http://" << hc.host << ":" << api->port() << "/" << std::endl;
  }
  spdlog::info("scenario '{}', {} UAVs expected, planner {}, {} clock, DDS domain {}",
               mc.scenario.name, mc.expected_uavs, mc.planner,
               free_running ? "free-running" : "lockstep", domain);

  const auto phase = mission.run();
  if (api && linger > 0) {
    spdlog::info("mission over; serving REST for {:.0f} more seconds (SIGTERM ends it)", linger);
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(linger));
    while (!g_signalled && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  if (ros2_bridge) ros2_bridge->stop();
  (*bridge)->stop();
  if (api) {
    // The request that ended the mission (a REST stop) is still being answered on an I/O
    // thread: give its reply a moment to reach the client before the server goes (under
    // load the dashboard saw the connection close instead of its "ok"). A drain of the
    // answers in flight in HttpApi::stop would be exact; this is the small fix.
    if (linger <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(300));
    api->stop();
  }
  return phase == gs::protocol::MissionPhase::kComplete ? 0 : 3;
}
