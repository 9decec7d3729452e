#pragma once
// A real gsd for integration tests: started on a private DDS domain and partition, its REST
// port read from its log, plus a background reader of its server-sent events.

#include <httplib.h>

#include <atomic>
#include <mutex>
#include <nlohmann/json.hpp>
#include <regex>

#include "process.h"

namespace gs::testing {

class Gsd {
 public:
  Gsd(const std::filesystem::path& dir, const std::string& scenario, int uavs,
      std::vector<std::string> extra = {})
      : dir_(dir),
        domain_(testDomain(static_cast<uint32_t>(uavs) * 13 + extra.size())),
        partition_("it-" + std::to_string(::getpid()) + "-" + std::to_string(domain_)) {
    std::vector<std::string> args = {(binDir() / "gsd").string(),
                                     "--config",
                                     scenario,
                                     "--uavs",
                                     std::to_string(uavs),
                                     "--domain",
                                     std::to_string(domain_),
                                     "--partition",
                                     partition_,
                                     "--http",
                                     "127.0.0.1:0",
                                     "--token",
                                     token,
                                     "--out",
                                     (dir / "out").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    started_ = process.start(args, dir / "gsd.log");
    const std::regex re("listening on http://127.0.0.1:([0-9]+)/");
    for (int i = 0; i < 400 && started_ && port_ <= 0; ++i) {
      std::smatch m;
      const std::string log = process.log();
      if (std::regex_search(log, m, re)) port_ = std::stoi(m[1]);
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    }
  }
  ~Gsd() {
    stop_events_ = true;
    process.kill(SIGKILL);
    if (events_thread_.joinable()) events_thread_.join();
  }

  bool ok() const { return started_ && port_ > 0; }
  int port() const { return port_; }
  uint32_t domain() const { return domain_; }
  const std::string& partition() const { return partition_; }
  std::unique_ptr<httplib::Client> client() const {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", port_);
    c->set_read_timeout(10, 0);
    return c;
  }
  nlohmann::json get(const std::string& path) const {
    auto res = client()->Get(path.c_str());
    if (!res) return nullptr;
    return nlohmann::json::parse(res->body, nullptr, false);
  }

  // Starts collecting SSE events (type + JSON data) in the background.
  void collectEvents() {
    events_thread_ = std::thread([this] {
      httplib::Client c("127.0.0.1", port_);
      c.set_read_timeout(2, 0);
      std::string buf;
      while (!stop_events_) {
        c.Get("/api/v1/events", [&](const char* data, size_t n) {
          buf.append(data, n);
          size_t end;
          while ((end = buf.find("\n\n")) != std::string::npos) {
            parseEvent(buf.substr(0, end));
            buf.erase(0, end + 2);
          }
          return !stop_events_.load();
        });
      }
    });
  }
  std::vector<std::pair<std::string, nlohmann::json>> events() const {
    std::lock_guard lock(events_mutex_);
    return events_;
  }
  bool waitForEvent(const std::function<bool(const std::string&, const nlohmann::json&)>& pred,
                    std::chrono::seconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      for (const auto& [t, d] : events()) {
        if (pred(t, d)) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  const std::string token = "it-token";
  Process process;

 private:
  void parseEvent(const std::string& block) {
    std::string type, data;
    std::istringstream in(block);
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("event: ", 0) == 0) type = line.substr(7);
      if (line.rfind("data: ", 0) == 0) data = line.substr(6);
    }
    if (type.empty()) return;
    std::lock_guard lock(events_mutex_);
    events_.emplace_back(type, nlohmann::json::parse(data, nullptr, false));
  }

  std::filesystem::path dir_;
  uint32_t domain_;
  std::string partition_;
  bool started_ = false;
  int port_ = -1;
  std::atomic<bool> stop_events_{false};
  std::thread events_thread_;
  mutable std::mutex events_mutex_;
  std::vector<std::pair<std::string, nlohmann::json>> events_;
};

}  // namespace gs::testing
