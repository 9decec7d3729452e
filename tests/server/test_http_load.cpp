// The REST front end under a denial-of-service load, on loopback: 200 open event streams,
// 50 sockets sending their headers one line every 2 s, and one client uploading an endless
// chunked body without a token — while plain GETs are timed. Prints the latency percentiles;
// asserts only that nothing starves (every GET answered, p99 under a generous bound) and that
// the upload is refused without being buffered.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <thread>
#include <vector>

#include "gs/server/http_api.h"
#include "raw_http.h"
#include "recording_service.h"

namespace gs::server {
namespace {

using namespace std::chrono_literals;
using testing::connectLoopback;
using testing::RawResponse;
using Clock = std::chrono::steady_clock;

constexpr int kSseClients = 200;
constexpr int kSlowClients = 50;
constexpr auto kSlowLineEvery = 2s;

long rssKb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

// Drives every hostile socket from one thread with poll(), reconnecting the ones the server
// closes so that the pressure never lets up.
class Attack {
 public:
  explicit Attack(int port) : port_(port) {}
  ~Attack() { stop(); }

  void start() {
    for (int i = 0; i < kSseClients; ++i) open(Kind::kSse);
    for (int i = 0; i < kSlowClients; ++i) open(Kind::kSlow);
    open(Kind::kChunked);
    thread_ = std::thread([this] { loop(); });
  }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    for (auto& s : socks_) {
      if (s.fd >= 0) ::close(s.fd);
    }
    socks_.clear();
  }

  std::atomic<int> sse_ok{0}, sse_refused{0}, slow_closed{0}, upload_answers{0}, upload_accepted{0};
  std::atomic<int64_t> upload_bytes{0}, sse_bytes{0};

 private:
  enum class Kind { kSse, kSlow, kChunked };
  struct Sock {
    Kind kind = Kind::kSse;
    int fd = -1;
    bool sent_head = false;
    bool saw_status = false;
    std::string in;
    int lines = 0;
    Clock::time_point next_line;
  };

  void open(Kind kind) {
    Sock s;
    s.kind = kind;
    s.fd = connectLoopback(port_, true);
    s.next_line = Clock::now() + kSlowLineEvery;
    socks_.push_back(std::move(s));
  }

  void reopen(Sock& s) {
    if (s.fd >= 0) ::close(s.fd);
    const Kind k = s.kind;
    s = Sock();
    s.kind = k;
    s.fd = connectLoopback(port_, true);
    s.next_line = Clock::now() + kSlowLineEvery;
  }

  void onStatus(Sock& s) {
    if (s.saw_status || s.in.size() < 12) return;
    s.saw_status = true;
    const int status = std::atoi(s.in.c_str() + 9);
    if (s.kind == Kind::kSse) (status == 200 ? sse_ok : sse_refused)++;
    if (s.kind == Kind::kChunked) {
      ++upload_answers;
      if (status < 400) ++upload_accepted;
    }
  }

  void loop() {
    const std::string chunk = [] {
      std::string c = "10000\r\n" + std::string(0x10000, 'z') + "\r\n";
      return c;
    }();
    std::vector<pollfd> fds;
    while (!stop_) {
      fds.clear();
      for (auto& s : socks_) {
        short ev = POLLIN;
        if (!s.sent_head || s.kind == Kind::kChunked) ev |= POLLOUT;
        fds.push_back({s.fd, ev, 0});
      }
      ::poll(fds.data(), fds.size(), 50);
      const auto now = Clock::now();
      for (size_t i = 0; i < socks_.size(); ++i) {
        Sock& s = socks_[i];
        const short re = fds[i].revents;
        if (re & POLLIN) {
          char buf[16384];
          const ssize_t n = ::recv(s.fd, buf, sizeof buf, MSG_DONTWAIT);
          if (n > 0) {
            if (!s.saw_status) s.in.append(buf, static_cast<size_t>(n));
            if (s.kind == Kind::kSse) sse_bytes += n;
            onStatus(s);
          } else if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK)) {
            if (s.kind == Kind::kSlow) ++slow_closed;
            if (s.kind == Kind::kSse && !s.saw_status) ++sse_refused;
            reopen(s);
            continue;
          }
        }
        if ((re & (POLLERR | POLLHUP)) && !(re & POLLIN)) {
          if (s.kind == Kind::kSlow) ++slow_closed;
          reopen(s);
          continue;
        }
        if (!(re & POLLOUT) && !s.sent_head) continue;
        if (!s.sent_head && (re & POLLOUT)) {
          std::string head;
          switch (s.kind) {
            case Kind::kSse:
              head = "GET /api/v1/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
              break;
            case Kind::kSlow:
              head = "GET /api/v1/status HTTP/1.1\r\n";
              break;
            case Kind::kChunked:
              head =
                  "POST /api/v1/uavs/1/frames HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                  "Content-Type: multipart/form-data; boundary=b\r\n"
                  "Transfer-Encoding: chunked\r\n\r\n";
              break;
          }
          if (::send(s.fd, head.data(), head.size(), MSG_NOSIGNAL | MSG_DONTWAIT) !=
              static_cast<ssize_t>(head.size())) {
            reopen(s);
            continue;
          }
          s.sent_head = true;
          continue;
        }
        if (s.kind == Kind::kSlow && now >= s.next_line) {
          const std::string line = "X-Slow-" + std::to_string(s.lines++) + ": 1\r\n";
          ::send(s.fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
          s.next_line = now + kSlowLineEvery;
        }
        if (s.kind == Kind::kChunked && (re & POLLOUT)) {
          const ssize_t n = ::send(s.fd, chunk.data(), chunk.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
          if (n > 0) {
            upload_bytes += n;
            // A partial chunk would corrupt the framing; a new connection starts clean.
            if (n != static_cast<ssize_t>(chunk.size())) reopen(s);
          } else if (errno != EAGAIN && errno != EWOULDBLOCK) {
            reopen(s);
          }
        }
      }
    }
  }

  int port_;
  std::vector<Sock> socks_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())));
  return v[i];
}

TEST(HttpLoad, GetsAreAnsweredWhileStreamsSlowHeadersAndAChunkedFloodHoldSockets) {
  rlimit lim{};
  ::getrlimit(RLIMIT_NOFILE, &lim);
  if (lim.rlim_cur < 2048 && lim.rlim_max >= 2048) {
    lim.rlim_cur = 2048;
    ::setrlimit(RLIMIT_NOFILE, &lim);
  }
  testing::RecordingService service;
  EventBus bus;
  HttpConfig cfg;
  cfg.port = 0;
  cfg.token = "load-test-token";
  HttpApi api(cfg, &service, &bus);
  std::string err;
  ASSERT_TRUE(api.start(&err)) << err;
  const long rss0 = rssKb();

  Attack attack(api.port());
  attack.start();
  std::atomic<bool> publishing{true};
  std::thread publisher([&] {
    for (int i = 0; publishing; ++i) {
      bus.publish("frame", {{"seq", i}, {"uav", 1}});
      std::this_thread::sleep_for(50ms);
    }
  });
  // Until the streams are open and the slow sockets have sent a few lines.
  for (int i = 0; i < 100 && attack.sse_ok + attack.sse_refused < kSseClients; ++i) {
    std::this_thread::sleep_for(50ms);
  }
  std::this_thread::sleep_for(3s);

  const std::vector<std::string> routes = {
      "/api/v1/status", "/api/v1/uavs", "/api/v1/uavs/1",   "/api/v1/metrics",
      "/api/v1/plan",   "/metrics",     "/api/v1/clusters", "/api/v1/openapi.json"};
  std::vector<double> ms;
  int failed = 0;
  const auto t_end = Clock::now() + 8s;
  for (int i = 0; Clock::now() < t_end; ++i) {
    const RawResponse r = testing::rawGet(api.port(), routes[i % routes.size()], 3s);
    if (r.status != 200) ++failed;
    ms.push_back(static_cast<double>(r.elapsed.count()) / 1000.0);
    std::this_thread::sleep_for(10ms);
  }
  const int sse_ok = attack.sse_ok, sse_refused = attack.sse_refused;
  const long rss1 = rssKb();
  publishing = false;
  publisher.join();
  attack.stop();
  api.stop();

  std::printf(
      "REST under load: %zu GETs, %d failed; latency ms p50 %.2f p90 %.2f p99 %.2f max %.2f\n"
      "  %d event streams open (%d refused), %d slow-header sockets closed by the server,\n"
      "  chunked upload without token: %.1f MB sent, %d answers (%d accepted); RSS %ld -> %ld "
      "kB\n",
      ms.size(), failed, percentile(ms, 0.5), percentile(ms, 0.9), percentile(ms, 0.99),
      percentile(ms, 1.0), sse_ok, sse_refused, attack.slow_closed.load(),
      static_cast<double>(attack.upload_bytes) / 1e6, attack.upload_answers.load(),
      attack.upload_accepted.load(), rss0, rss1);
  std::fflush(stdout);

  EXPECT_EQ(failed, 0);
  EXPECT_LT(percentile(ms, 0.99), 1000.0) << "GETs starved";
  EXPECT_EQ(sse_ok, kSseClients) << "every one of the 200 streams fits under the cap";
  EXPECT_EQ(attack.upload_accepted, 0);
  EXPECT_LT(rss1 - rss0, 200 * 1024) << "the unauthorised body must not be buffered";
}

}  // namespace
}  // namespace gs::server
