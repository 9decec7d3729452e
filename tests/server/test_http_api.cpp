// The REST layer on a real socket: routes, bearer auth, error mapping, body limit, SSE.
// The mission behind it is a small recording service, so these tests see only HTTP behaviour;
// gsd's own tests exercise the same routes against the real mission.
#include "gs/server/http_api.h"

#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <thread>

namespace gs::server {
namespace {

using nlohmann::json;

class RecordingService : public MissionService {
 public:
  json status() const override { return {{"state", started ? "running" : "waiting"}}; }
  json uavs() const override { return json::array({json{{"id", 1}}}); }
  std::optional<json> uav(int id) const override {
    if (id != 1) return std::nullopt;
    return json{{"id", 1}};
  }
  json ises() const override { return json::array(); }
  json viewpoints() const override { return json::array(); }
  json clusters() const override { return json::object(); }
  json plan() const override { return json::object(); }
  json metrics() const override { return {{"frames", frames.load()}}; }
  std::string prometheusMetrics() const override { return "gs_frames_total 0\n"; }
  std::string meshPly() const override { return "ply\n"; }
  std::string octomapBt() const override { return "bt"; }
  std::string mapSnapshot() const override { return "snap"; }
  std::optional<ApiError> startMission() override {
    started = true;
    return std::nullopt;
  }
  std::optional<ApiError> stopMission() override {
    started = false;
    return std::nullopt;
  }
  // UAV 1 has a 10 x 5 camera (raw uploads are 100 bytes).
  std::optional<ApiError> uploadCamera(int id, protocol::CameraModel* camera) const override {
    if (id != 1) return ApiError{404, "id", "no UAV"};
    camera->width = 10;
    camera->height = 5;
    camera->fx = camera->fy = 5;
    camera->cx = 5;
    camera->cy = 2.5;
    return std::nullopt;
  }
  std::optional<ApiError> submitFrame(protocol::DepthFrame f, json* summary) override {
    ++frames;
    *summary = {{"seq", f.seq}, {"pixels", f.image.depth_mm.size()}};
    return std::nullopt;
  }
  std::atomic<bool> started{false};
  std::atomic<int> frames{0};
};

class HttpApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    HttpConfig cfg;
    cfg.port = 0;
    cfg.token = "secret";
    cfg.max_body_bytes = 4096;
    cfg.threads = 8;
    api = std::make_unique<HttpApi>(cfg, &service, &bus);
    std::string err;
    ASSERT_TRUE(api->start(&err)) << err;
    client = std::make_unique<httplib::Client>("127.0.0.1", api->port());
    client->set_read_timeout(5, 0);
  }
  void TearDown() override { api->stop(); }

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
  // threads = 8 leaves 4 stream slots.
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
  auto st = client->Get("/api/v1/status");
  ASSERT_TRUE(st);
  EXPECT_EQ(st->status, 200);
  done = true;
  bus.publish("wake", json::object());
  for (auto& t : readers) t.join();
}

}  // namespace
}  // namespace gs::server
