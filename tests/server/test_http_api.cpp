// The REST layer on a real socket: routes, bearer auth, error mapping, body limit, SSE, and
// the attacks it must withstand (unauthorised and chunked bodies, slow headers, too many
// connections or streams, guessed tokens, paths outside the dashboard).
// The mission behind it is a small recording service, so these tests see only HTTP behaviour;
// gsd's own tests exercise the same routes against the real mission.
#include "gs/server/http_api.h"

#include <gtest/gtest.h>
#include <httplib.h>

#include <sys/stat.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>

#include "raw_http.h"
#include "recording_service.h"

namespace gs::server {
namespace {

using nlohmann::json;

using testing::RecordingService;

class HttpApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    HttpConfig cfg;
    cfg.port = 0;
    cfg.token = "secret";
    cfg.max_body_bytes = 4096;
    cfg.threads = 4;
    cfg.max_event_streams = 4;
    configure(cfg);
    api = std::make_unique<HttpApi>(cfg, &service, &bus);
    std::string err;
    ASSERT_TRUE(api->start(&err)) << err;
    client = std::make_unique<httplib::Client>("127.0.0.1", api->port());
    client->set_read_timeout(5, 0);
  }
  void TearDown() override { api->stop(); }
  virtual void configure(HttpConfig&) {}

  httplib::Headers auth(const std::string& token = "secret") {
    return {{"Authorization", "Bearer " + token}};
  }

  RecordingService service;
  EventBus bus;
  std::unique_ptr<HttpApi> api;
  std::unique_ptr<httplib::Client> client;
};

TEST_F(HttpApiTest, EveryDocumentedGetRouteAnswers) {
  const auto doc = HttpApi::openApi();
  ASSERT_EQ(doc["openapi"], "3.0.3");
  int checked = 0;
  for (const auto& [path, ops] : doc["paths"].items()) {
    if (!ops.contains("get") || path == "/api/v1/events") continue;
    std::string url = path;
    if (auto p = url.find("{id}"); p != std::string::npos) url.replace(p, 4, "1");
    auto res = client->Get(url.c_str());
    ASSERT_TRUE(res) << url;
    EXPECT_EQ(res->status, 200) << url << " " << res->body;
    ++checked;
  }
  EXPECT_GE(checked, 13);
}

TEST_F(HttpApiTest, WritesNeedTheRightToken) {
  auto none = client->Post("/api/v1/mission/start");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401);
  EXPECT_EQ(json::parse(none->body)["field"], "Authorization");
  auto wrong = client->Post("/api/v1/mission/start", auth("guess"), "", "application/json");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 401);
  EXPECT_FALSE(service.started);
  auto ok = client->Post("/api/v1/mission/start", auth(), "", "application/json");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_TRUE(service.started);
}

TEST_F(HttpApiTest, UnknownUavAndRouteAre404WithJson) {
  auto res = client->Get("/api/v1/uavs/7");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);
  EXPECT_EQ(json::parse(res->body)["field"], "id");
  auto bad = client->Get("/api/v1/uavs/x1");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  auto route = client->Get("/api/v1/nothing");
  ASSERT_TRUE(route);
  EXPECT_EQ(route->status, 404);
  EXPECT_TRUE(json::parse(route->body).contains("error"));
}

constexpr const char* kMeta =
    R"({"seq": 1, "T_W_B": {"translation": [0, 0, 2],
        "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}}})";

TEST_F(HttpApiTest, FrameUploadValidatesParts) {
  httplib::MultipartFormDataItems items = {
      {"meta", kMeta, "", "application/json"},
      {"depth", std::string(100, '\0'), "d.raw", "application/octet-stream"}};
  auto ok = client->Post("/api/v1/uavs/1/frames", auth(), items);
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200) << ok->body;
  EXPECT_EQ(json::parse(ok->body)["pixels"], 50);
  EXPECT_EQ(service.frames, 1);

  // Decoded in the HTTP layer: a wrong raw size or an unknown UAV never reaches the mission.
  httplib::MultipartFormDataItems short_raw = {
      {"meta", kMeta, "", "application/json"},
      {"depth", std::string(99, '\0'), "d.raw", "application/octet-stream"}};
  auto s = client->Post("/api/v1/uavs/1/frames", auth(), short_raw);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->status, 400);
  EXPECT_EQ(json::parse(s->body)["field"], "depth");
  auto unknown = client->Post("/api/v1/uavs/7/frames", auth(), items);
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 404);
  EXPECT_EQ(service.frames, 1);

  httplib::MultipartFormDataItems missing = {{"meta", "{}", "", "application/json"}};
  auto m = client->Post("/api/v1/uavs/1/frames", auth(), missing);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->status, 400);
  EXPECT_EQ(json::parse(m->body)["field"], "depth");

  httplib::MultipartFormDataItems malformed = {{"meta", "{oops", "", "application/json"},
                                               {"depth", "x", "d.png", "image/png"}};
  auto bad = client->Post("/api/v1/uavs/1/frames", auth(), malformed);
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_EQ(json::parse(bad->body)["field"], "meta");
  EXPECT_EQ(service.frames, 1);
}

TEST_F(HttpApiTest, OversizeBodyIs413) {
  auto res =
      client->Post("/api/v1/mission/stop", auth(), std::string(10000, 'x'), "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 413);
}

TEST_F(HttpApiTest, EventStreamDeliversPublishedEventsWhilePlainRequestsStillWork) {
  std::atomic<int> received{0};
  std::vector<std::thread> readers;
  std::vector<std::unique_ptr<httplib::Client>> clients;
  for (int i = 0; i < 3; ++i) {
    clients.push_back(std::make_unique<httplib::Client>("127.0.0.1", api->port()));
    auto* c = clients.back().get();
    c->set_read_timeout(5, 0);
    readers.emplace_back([c, &received] {
      std::string buf;
      c->Get("/api/v1/events", [&](const char* data, size_t n) {
        buf.append(data, n);
        if (buf.find("event: hello") != std::string::npos) {
          ++received;
          return false;
        }
        return true;
      });
    });
  }
  // Plain requests are served while the three streams are open.
  for (int tries = 0; tries < 100 && bus.subscriberCount() < 3; ++tries) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(bus.subscriberCount(), 3u);
  auto st = client->Get("/api/v1/status");
  ASSERT_TRUE(st);
  EXPECT_EQ(st->status, 200);
  bus.publish("hello", {{"x", 1}});
  for (auto& t : readers) t.join();
  EXPECT_EQ(received, 3);
}

TEST_F(HttpApiTest, TooManyStreamsAre503NotStarvation) {
  // max_event_streams = 4.
  std::vector<std::thread> readers;
  std::vector<std::unique_ptr<httplib::Client>> clients;
  std::atomic<bool> done{false};
  for (int i = 0; i < 4; ++i) {
    clients.push_back(std::make_unique<httplib::Client>("127.0.0.1", api->port()));
    auto* c = clients.back().get();
    readers.emplace_back([c, &done] {
      c->Get("/api/v1/events", [&](const char*, size_t) { return !done.load(); });
    });
  }
  for (int tries = 0; tries < 100 && bus.subscriberCount() < 4; ++tries) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  auto extra = client->Get("/api/v1/events");
  ASSERT_TRUE(extra);
  EXPECT_EQ(extra->status, 503);
  EXPECT_FALSE(extra->get_header_value("Retry-After").empty());
  EXPECT_EQ(json::parse(extra->body)["field"], "events");
  auto st = client->Get("/api/v1/status");
  ASSERT_TRUE(st);
  EXPECT_EQ(st->status, 200);
  done = true;
  bus.publish("wake", json::object());
  for (auto& t : readers) t.join();
}

using testing::connectLoopback;
using testing::rawGet;
using testing::rawRequest;
using testing::readResponse;
using testing::sendAll;
using namespace std::chrono_literals;

TEST_F(HttpApiTest, PostWithoutABodyOrContentLengthIsServedAtOnce) {
  // The README's `curl -X POST -H 'Authorization: Bearer ...' .../mission/start`.
  const auto r = rawRequest(api->port(),
                            "POST /api/v1/mission/start HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                            "Authorization: Bearer secret\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(r.status, 200) << r.head << r.body;
  EXPECT_LT(r.elapsed, 1s);
  EXPECT_TRUE(service.started);
}

TEST_F(HttpApiTest, KeepAliveServesSeveralRequestsOnOneConnection) {
  const int fd = connectLoopback(api->port());
  ASSERT_GE(fd, 0);
  const std::string get = "GET /api/v1/status HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ASSERT_TRUE(sendAll(fd, get + get));  // pipelined
  std::string carry;                    // both responses may arrive in one read
  for (int i = 0; i < 2; ++i) {
    const auto r = readResponse(fd, std::chrono::steady_clock::now(), 2s, 1 << 20, &carry);
    EXPECT_EQ(r.status, 200) << i;
    EXPECT_EQ(json::parse(r.body)["state"], "waiting");
  }
  ::close(fd);
}

TEST_F(HttpApiTest, TokenMustMatchExactly) {
  for (const std::string t : {"secre", "secretx", "Secret", "", "secret_", "secretsecret"}) {
    auto res = client->Post("/api/v1/mission/start", auth(t), "", "application/json");
    ASSERT_TRUE(res) << t;
    EXPECT_EQ(res->status, 401) << t;
  }
  auto basic = client->Post("/api/v1/mission/start", {{"Authorization", "Basic c2VjcmV0"}}, "",
                            "application/json");
  ASSERT_TRUE(basic);
  EXPECT_EQ(basic->status, 401);
  EXPECT_FALSE(service.started);
}

TEST_F(HttpApiTest, UnauthorisedChunkedBodyIsRefusedBeforeAnyOfItIsRead) {
  const int fd = connectLoopback(api->port());
  ASSERT_GE(fd, 0);
  ASSERT_TRUE(sendAll(fd,
                      "POST /api/v1/uavs/1/frames HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                      "Content-Type: multipart/form-data; boundary=b\r\n"
                      "Transfer-Encoding: chunked\r\n\r\n"));
  // The answer comes with the headers alone: no byte of the body has been sent.
  const auto r = readResponse(fd, std::chrono::steady_clock::now(), 2s, 0);
  EXPECT_EQ(r.status, 401) << r.head;
  EXPECT_EQ(r.header("Connection"), "close");
  // The server swallows at most a little of what follows, then hangs up.
  const std::string chunk = "10000\r\n" + std::string(0x10000, 'z') + "\r\n";
  size_t sent = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (sent < (256u << 20) && std::chrono::steady_clock::now() - t0 < 10s) {
    pollfd p{fd, POLLOUT, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const ssize_t n = ::send(fd, chunk.data(), chunk.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) continue;
    if (n <= 0) break;
    sent += static_cast<size_t>(n);
  }
  ::close(fd);
  EXPECT_LT(sent, 64u << 20) << "the server kept reading an unauthorised body";
  EXPECT_EQ(service.frames, 0);
}

TEST_F(HttpApiTest, ChunkedBodyOverTheLimitIs413) {
  std::string body;
  for (int i = 0; i < 10; ++i) body += "400\r\n" + std::string(0x400, 'x') + "\r\n";
  body += "0\r\n\r\n";
  const auto r = rawRequest(api->port(),
                            "POST /api/v1/mission/stop HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                            "Authorization: Bearer secret\r\nTransfer-Encoding: chunked\r\n\r\n" +
                                body);
  EXPECT_EQ(r.status, 413) << r.head;
  EXPECT_EQ(json::parse(r.body)["field"], "body");
  // Within the limit, chunked is fine.
  const auto ok = rawRequest(api->port(),
                             "POST /api/v1/mission/start HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                             "Authorization: Bearer secret\r\nTransfer-Encoding: chunked\r\n"
                             "Connection: close\r\n\r\n2\r\n{}\r\n0\r\n\r\n");
  EXPECT_EQ(ok.status, 200) << ok.head;
  EXPECT_TRUE(service.started);
}

TEST_F(HttpApiTest, ExpectContinueIsAnsweredOnlyWithTheRightToken) {
  const int fd = connectLoopback(api->port());
  ASSERT_GE(fd, 0);
  ASSERT_TRUE(sendAll(fd,
                      "POST /api/v1/mission/start HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                      "Authorization: Bearer secret\r\nContent-Length: 2\r\n"
                      "Expect: 100-continue\r\n\r\n"));
  char buf[64] = {};
  pollfd p{fd, POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 2000), 1);
  const ssize_t n = ::recv(fd, buf, sizeof buf - 1, 0);
  ASSERT_GT(n, 0);
  EXPECT_EQ(std::string(buf, static_cast<size_t>(n)), "HTTP/1.1 100 Continue\r\n\r\n");
  ASSERT_TRUE(sendAll(fd, "{}"));
  const auto r = readResponse(fd, std::chrono::steady_clock::now(), 2s);
  EXPECT_EQ(r.status, 200);
  ::close(fd);
  const auto no = rawRequest(api->port(),
                             "POST /api/v1/mission/stop HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                             "Content-Length: 100000000\r\nExpect: 100-continue\r\n\r\n");
  EXPECT_EQ(no.status, 401);
  EXPECT_TRUE(service.started);
}

class HttpApiShortTimeouts : public HttpApiTest {
  void configure(HttpConfig& cfg) override {
    cfg.header_timeout = 600ms;
    cfg.idle_timeout = 600ms;
    cfg.max_connections = 24;
    cfg.auth_failures = 3;
    cfg.auth_window = 1500ms;
  }
};

TEST_F(HttpApiShortTimeouts, SlowHeadersAreCutOffAtTheHeaderDeadline) {
  std::vector<int> slow;
  for (int i = 0; i < 8; ++i) {
    const int fd = connectLoopback(api->port());
    ASSERT_GE(fd, 0);
    ASSERT_TRUE(sendAll(fd, "GET /api/v1/status HTTP/1.1\r\n"));
    slow.push_back(fd);
  }
  // One header line every 200 ms keeps each socket busy, never finished.
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<bool> open(slow.size(), true);
  int line = 0;
  while (std::chrono::steady_clock::now() - t0 < 2s) {
    for (size_t i = 0; i < slow.size(); ++i) {
      if (!open[i]) continue;
      const std::string h = "X-Slow-" + std::to_string(line) + ": 1\r\n";
      if (::send(slow[i], h.data(), h.size(), MSG_NOSIGNAL) <= 0) open[i] = false;
      char c;
      if (::recv(slow[i], &c, 1, MSG_DONTWAIT) == 0) open[i] = false;
    }
    ++line;
    // Plain requests are answered meanwhile.
    const auto st = rawGet(api->port(), "/api/v1/status", 1s);
    EXPECT_EQ(st.status, 200);
    EXPECT_LT(st.elapsed, 500ms);
    std::this_thread::sleep_for(200ms);
  }
  for (size_t i = 0; i < slow.size(); ++i) {
    EXPECT_FALSE(open[i]) << "socket " << i << " still open after 2 s of slow headers";
    ::close(slow[i]);
  }
}

TEST_F(HttpApiShortTimeouts, IdleConnectionsAreClosed) {
  const int fd = connectLoopback(api->port());
  ASSERT_GE(fd, 0);
  pollfd p{fd, POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 3000), 1);
  char c;
  EXPECT_EQ(::recv(fd, &c, 1, 0), 0) << "expected the server to close an idle connection";
  ::close(fd);
}

TEST_F(HttpApiShortTimeouts, ConnectionsBeyondTheCapAre503WithRetryAfter) {
  std::vector<int> held;
  for (int i = 0; i < 24; ++i) held.push_back(connectLoopback(api->port()));
  std::this_thread::sleep_for(100ms);
  const auto busy = rawGet(api->port(), "/api/v1/status", 2s);
  EXPECT_EQ(busy.status, 503);
  EXPECT_FALSE(busy.header("Retry-After").empty());
  EXPECT_EQ(json::parse(busy.body)["field"], "connections");
  for (int fd : held) ::close(fd);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(rawGet(api->port(), "/api/v1/status", 2s).status, 200);
}

TEST_F(HttpApiShortTimeouts, FailedTokensAreThrottledPerAddress) {
  for (int i = 0; i < 3; ++i) {
    auto res = client->Post("/api/v1/mission/start", auth("guess" + std::to_string(i)), "",
                            "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 401);
  }
  // Over the limit even the right token waits: guessing cannot go on at full speed.
  auto blocked = client->Post("/api/v1/mission/start", auth(), "", "application/json");
  ASSERT_TRUE(blocked);
  EXPECT_EQ(blocked->status, 429);
  EXPECT_FALSE(blocked->get_header_value("Retry-After").empty());
  EXPECT_EQ(json::parse(blocked->body)["field"], "Authorization");
  EXPECT_FALSE(service.started);
  // Reads are not throttled, and the window ends.
  EXPECT_EQ(client->Get("/api/v1/status")->status, 200);
  std::this_thread::sleep_for(1600ms);
  auto ok = client->Post("/api/v1/mission/start", auth(), "", "application/json");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_TRUE(service.started);
}

class HttpApiStatic : public HttpApiTest {
 protected:
  void configure(HttpConfig& cfg) override {
    dir = std::filesystem::temp_directory_path() / ("gs_static_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    auto put = [&](const std::string& rel, const std::string& text) {
      std::filesystem::create_directories((dir / rel).parent_path());
      std::ofstream(dir / rel) << text;
    };
    put("index.html",
        R"(<script type="importmap">{"imports": {"lib": "./node_modules/lib/build/lib.module.js",
           "lib/addons/": "./node_modules/lib/addons/"}}</script>)");
    put("js/main.js", "export const x = 1;");
    put("css/a.css", "body {}");
    put("package.json", "{}");
    put("package-lock.json", "{}");
    put(".env", "TOKEN=1");
    put("js/.hidden.js", "x");
    put("node_modules/lib/build/lib.module.js", "import './lib.core.js';");
    put("node_modules/lib/build/lib.core.js", "export {};");
    put("node_modules/lib/package.json", "{}");
    put("node_modules/lib/README.md", "read me");
    put("node_modules/lib/addons/controls/Orbit.js", "export {};");
    put("node_modules/other/index.js", "evil");
    cfg.static_dir = dir.string();
  }
  void TearDown() override {
    HttpApiTest::TearDown();
    std::filesystem::remove_all(dir);
  }
  std::filesystem::path dir;
};

TEST_F(HttpApiStatic, OnlyTheDashboardsOwnFilesAreServed) {
  for (const char* path :
       {"/", "/index.html", "/js/main.js", "/css/a.css", "/node_modules/lib/build/lib.module.js",
        "/node_modules/lib/build/lib.core.js", "/node_modules/lib/addons/controls/Orbit.js"}) {
    const auto r = rawGet(api->port(), path);
    EXPECT_EQ(r.status, 200) << path;
  }
  EXPECT_EQ(rawGet(api->port(), "/js/main.js").header("Content-Type").rfind("text/javascript", 0),
            0u);
  for (const char* path :
       {"/package.json", "/package-lock.json", "/.env", "/js/.hidden.js", "/node_modules/",
        "/node_modules/lib/package.json", "/node_modules/lib/README.md",
        "/node_modules/other/index.js", "/nothing.html"}) {
    const auto r = rawGet(api->port(), path);
    EXPECT_EQ(r.status, 404) << path;
    EXPECT_TRUE(json::parse(r.body).contains("error")) << path;
  }
  for (const char* path : {"/index.html%00.js", "/js/../package.json", "/%2e%2e/etc/passwd",
                           "/js/%5c..%5cpackage.json", "/index.html%zz"}) {
    const auto r = rawGet(api->port(), path);
    EXPECT_EQ(r.status, 400) << path;
    EXPECT_EQ(json::parse(r.body)["field"], "path") << path;
  }
}

}  // namespace
}  // namespace gs::server
