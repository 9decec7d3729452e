// bench_dds_security: what DDS Security costs a depth frame (issue 23 item 1). A UAV process
// writes 752×434 DepthFrames back to back to a station process (reliable, as gsd and uav-sim
// do), once plain and once with the fleet's keys (authenticated, payloads AES-GCM encrypted,
// submessages signed); the modes alternate over --rounds so machine noise hits both. Reports
// frames/s and one-way latency (CLOCK_MONOTONIC stamped at write, read at take: one host) as
// medians over rounds, and secure ÷ plain.
//   bench_dds_security [--frames N] [--rounds R]
// Two processes, because Cyclone takes one security configuration per domain and process.

#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "../../protocol/sample_messages.h"
#include "gs/protocol/dds.h"
#include "gs/protocol/fleet_keys.h"

namespace {

using namespace gs::protocol;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

int64_t monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

DdsConfig config(uint32_t domain, const std::string& keys, const std::string& identity) {
  DdsConfig c;
  c.domain_id = domain;
  c.partition = "gs-bench-sec";
  c.security_dir = keys;
  c.security_identity = keys.empty() ? "" : identity;
  return c;
}

int writerMain(uint32_t domain, const std::string& keys, int frames) {
  auto p = Participant::create(config(domain, keys, uavIdentity(0)));
  if (!p) return std::fprintf(stderr, "writer: %s\n", p.error().message().c_str()), 2;
  auto w = Writer<DepthFrame>::create(*p);
  if (!w || !w->waitForReaders(1, 30s)) return std::fprintf(stderr, "writer: no reader\n"), 2;
  DepthFrame f = testing::sampleFrame(752, 434, 1);
  f.uav_id = 0;
  for (int i = 0; i < frames; ++i) {
    f.seq = static_cast<uint64_t>(i + 1);
    f.stamp_ns = monotonicNs();
    if (auto e = w->write(f)) return std::fprintf(stderr, "writer: %s\n", e->message().c_str()), 2;
  }
  w->waitForAcks(30s);
  return 0;
}

struct RoundResult {
  double frames_per_s = 0, latency_median_ms = 0, latency_p95_ms = 0;
  bool ok = false;
};

RoundResult stationRound(const std::string& self, uint32_t domain, const std::string& keys,
                         int frames) {
  RoundResult r;
  auto p = Participant::create(config(domain, keys, stationIdentity()));
  if (!p) return std::fprintf(stderr, "station: %s\n", p.error().message().c_str()), r;
  auto reader = Reader<DepthFrame>::create(*p);
  if (!reader) return r;
  const pid_t child = fork();
  if (child == 0) {
    const std::string d = std::to_string(domain), n = std::to_string(frames);
    execl(self.c_str(), self.c_str(), "--writer", d.c_str(), keys.empty() ? "-" : keys.c_str(),
          n.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::vector<double> latency_ms;
  int64_t first = 0, last = 0;
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  while (static_cast<int>(latency_ms.size()) < frames &&
         std::chrono::steady_clock::now() < deadline) {
    reader->waitForData(100ms);
    Batch<DepthFrame> b = reader->take(8);
    const int64_t now = monotonicNs();
    for (const auto& f : b.messages) {
      if (first == 0) first = now;
      last = now;
      latency_ms.push_back(static_cast<double>(now - f.stamp_ns) / 1e6);
    }
  }
  int status = 0;
  waitpid(child, &status, 0);
  if (static_cast<int>(latency_ms.size()) < frames || !WIFEXITED(status) ||
      WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "station: got %zu of %d frames\n", latency_ms.size(), frames);
    return r;
  }
  std::sort(latency_ms.begin(), latency_ms.end());
  r.latency_median_ms = latency_ms[latency_ms.size() / 2];
  r.latency_p95_ms = latency_ms[latency_ms.size() * 95 / 100];
  r.frames_per_s = (frames - 1) / (static_cast<double>(last - first) / 1e9);
  r.ok = true;
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 5 && std::string(argv[1]) == "--writer") {
    const std::string keys = argv[3];
    return writerMain(static_cast<uint32_t>(std::stoul(argv[2])), keys == "-" ? "" : keys,
                      std::stoi(argv[4]));
  }
  int frames = 300, rounds = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--frames") frames = std::max(10, std::stoi(argv[i + 1]));
    if (std::string(argv[i]) == "--rounds") rounds = std::max(1, std::stoi(argv[i + 1]));
  }
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  const fs::path keys = fs::temp_directory_path() / ("gs-bench-keys-" + std::to_string(getpid()));
  FleetKeysOptions o;
  o.uavs = 1;
  if (auto e = makeFleetKeys(keys, o)) return std::fprintf(stderr, "%s\n", e->message().c_str()), 2;
  std::vector<double> fps[2], lat[2], p95[2];
  for (int round = 0; round < rounds; ++round) {
    for (int secure = 0; secure < 2; ++secure) {
      // A fresh domain per round: no discovery state carries over.
      const uint32_t domain =
          1 + (domainIdFromPid() + static_cast<uint32_t>(round * 2 + secure)) % 230;
      const RoundResult r = stationRound(self, domain, secure ? keys.string() : "", frames);
      if (!r.ok) return fs::remove_all(keys), 1;
      fps[secure].push_back(r.frames_per_s);
      lat[secure].push_back(r.latency_median_ms);
      p95[secure].push_back(r.latency_p95_ms);
    }
  }
  fs::remove_all(keys);
  std::printf(
      "bench_dds_security: %d frames of 752x434 per round, %d rounds, medians over rounds\n",
      frames, rounds);
  std::printf("| mode | frames/s | latency median (ms) | latency p95 (ms) |\n|---|---|---|---|\n");
  const char* names[2] = {"plain", "secure (auth + AES-GCM payload + signed submessages)"};
  for (int s = 0; s < 2; ++s) {
    std::printf("| %s | %.0f | %.2f | %.2f |\n", names[s], median(fps[s]), median(lat[s]),
                median(p95[s]));
  }
  std::printf("secure / plain: throughput %.2f, median latency %.2f\n",
              median(fps[1]) / median(fps[0]), median(lat[1]) / median(lat[0]));
  for (int s = 0; s < 2; ++s)
    std::printf(
        "BENCH {\"bench\":\"dds_security\",\"mode\":\"%s\",\"frames\":%d,"
        "\"rounds\":%d,\"frames_per_s\":%.2f,\"latency_median_ms\":%.4f,"
        "\"latency_p95_ms\":%.4f}\n",
        s == 0 ? "plain" : "secure", frames, rounds, median(fps[s]), median(lat[s]),
        median(p95[s]));
  return 0;
}
