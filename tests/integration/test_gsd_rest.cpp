// gsd's REST API against a real daemon: auth, error mapping, body limit, frame upload that is
// integrated, SSE with many streams, mesh and Prometheus exports, the OpenAPI route list.
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <assimp/Importer.hpp>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "gs/protocol/dds.h"
#include "gsd_fixture.h"

namespace gs::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr int kW = 64, kH = 48;

// A wall 3 m ahead of a camera at (0, -4, 2) looking along +y (optical z = world +y).
std::vector<uint16_t> wallDepth() { return std::vector<uint16_t>(kW * kH, 3000); }

std::string wallPng() {
  auto d = wallDepth();
  cv::Mat img(kH, kW, CV_16UC1, d.data());
  std::vector<uchar> buf;
  cv::imencode(".png", img, buf);
  return std::string(buf.begin(), buf.end());
}

std::string meta(uint64_t seq) {
  // Body yawed +90 deg: body x (camera forward) along world +y.
  const double s = std::sqrt(0.5);
  return json{{"seq", seq},
              {"stamp_ns", seq * 1000},
              {"T_W_B",
               {{"translation", {0.0, -4.0, 2.0}},
                {"rotation", {{"x", 0.0}, {"y", 0.0}, {"z", s}, {"w", s}}}}}}
      .dump();
}

class GsdRest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = tempDir("rest");
    gsd =
        std::make_unique<Gsd>(dir, (sourceDir() / "sim_clients/scenarios/box_small.yaml").string(),
                              8, std::vector<std::string>{"--start-timeout", "120"});
    ASSERT_TRUE(gsd->ok()) << gsd->process.log();
    // Register UAV 7 over DDS, as a UAV would (a fleet of 8: ids 0..7); the mission keeps
    // waiting for the other seven.
    protocol::DdsConfig cfg;
    cfg.domain_id = gsd->domain();
    cfg.partition = gsd->partition();
    auto p = protocol::Participant::create(cfg);
    ASSERT_TRUE(p.ok()) << p.error().message();
    participant = *p;
    auto w = protocol::Writer<protocol::UavHello>::create(participant);
    ASSERT_TRUE(w.ok());
    protocol::UavHello hello;
    hello.uav_id = 7;
    hello.camera = {kW, kH, 32, 32, 31.5, 23.5, 0.5, 8.0, {}};
    // Optical frame: z forward = body x, x right = -body y, y down = -body z.
    Eigen::Matrix3d R;
    R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    hello.camera.T_B_C.rotation = Eigen::Quaterniond(R);
    ASSERT_FALSE(w->write(hello));
    hello_writer = std::make_unique<protocol::Writer<protocol::UavHello>>(std::move(w).value());
    for (int i = 0; i < 200; ++i) {
      const json u = gsd->get("/api/v1/uavs");
      if (u.is_array() && u.size() == 1) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_EQ(gsd->get("/api/v1/uavs").size(), 1u);
    client = gsd->client();
  }
  void TearDown() override {
    gsd.reset();
    fs::remove_all(dir);
  }
  httplib::Headers auth(const std::string& t) { return {{"Authorization", "Bearer " + t}}; }
  httplib::Result postFrame(int uav, const std::string& meta_json, const std::string& depth,
                            const std::string& type, const std::string& token) {
    httplib::MultipartFormDataItems items = {{"meta", meta_json, "", "application/json"},
                                             {"depth", depth, "depth", type}};
    return client->Post(("/api/v1/uavs/" + std::to_string(uav) + "/frames").c_str(), auth(token),
                        items);
  }
  int framesIntegrated() { return gsd->get("/api/v1/status")["frames_integrated"].get<int>(); }

  fs::path dir;
  std::unique_ptr<Gsd> gsd;
  std::shared_ptr<protocol::Participant> participant;
  std::unique_ptr<protocol::Writer<protocol::UavHello>> hello_writer;
  std::unique_ptr<httplib::Client> client;
};

TEST_F(GsdRest, WritesWithoutTheTokenAre401AndChangeNothing) {
  auto none = client->Post("/api/v1/mission/start");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401);
  auto wrong = postFrame(7, meta(1), wallPng(), "image/png", "nope");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 401);
  EXPECT_EQ(json::parse(wrong->body)["field"], "Authorization");
  const json s = gsd->get("/api/v1/status");
  EXPECT_EQ(s["state"], "waiting");
  EXPECT_EQ(s["frames_received"], 0);
}

TEST_F(GsdRest, BadFramesAre400NamingTheFieldUnknownUavIs404OversizeIs413) {
  auto bad_json = postFrame(7, "{not json", wallPng(), "image/png", gsd->token);
  ASSERT_TRUE(bad_json);
  EXPECT_EQ(bad_json->status, 400);
  EXPECT_EQ(json::parse(bad_json->body)["field"], "meta");
  auto bad_png = postFrame(7, meta(1), "\x89PNG garbage", "image/png", gsd->token);
  ASSERT_TRUE(bad_png);
  EXPECT_EQ(bad_png->status, 400);
  EXPECT_EQ(json::parse(bad_png->body)["field"], "depth");
  auto nan_pose = postFrame(7, std::regex_replace(meta(1), std::regex("-4\\.0"), "NaN"), wallPng(),
                            "image/png", gsd->token);
  ASSERT_TRUE(nan_pose);
  EXPECT_EQ(nan_pose->status, 400);
  auto unknown = postFrame(99, meta(1), wallPng(), "image/png", gsd->token);
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 404);
  auto get_unknown = client->Get("/api/v1/uavs/99");
  ASSERT_TRUE(get_unknown);
  EXPECT_EQ(get_unknown->status, 404);
  auto big = client->Post("/api/v1/mission/stop", auth(gsd->token), std::string(17u << 20, 'x'),
                          "application/json");
  ASSERT_TRUE(big);
  EXPECT_EQ(big->status, 413);
  EXPECT_EQ(gsd->get("/api/v1/status")["frames_integrated"], 0);
}

TEST_F(GsdRest, ValidFramesAreIntegratedAndTheMeshOpensInAssimp) {
  auto ok = postFrame(7, meta(1), wallPng(), "image/png", gsd->token);
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200) << ok->body;
  auto d = wallDepth();
  auto raw =
      postFrame(7, meta(2), std::string(reinterpret_cast<const char*>(d.data()), d.size() * 2),
                "application/octet-stream", gsd->token);
  ASSERT_TRUE(raw);
  EXPECT_EQ(raw->status, 200) << raw->body;
  auto replay = postFrame(7, meta(2), wallPng(), "image/png", gsd->token);
  ASSERT_TRUE(replay);
  EXPECT_EQ(replay->status, 400) << "a repeated sequence number must be refused";
  for (int i = 0; i < 100 && framesIntegrated() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(framesIntegrated(), 2);
  EXPECT_GT(gsd->get("/api/v1/status")["blocks"].get<int>(), 0);

  auto mesh = client->Get("/api/v1/mesh.ply");
  ASSERT_TRUE(mesh);
  ASSERT_EQ(mesh->status, 200);
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFileFromMemory(mesh->body.data(), mesh->body.size(), 0, "ply");
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  ASSERT_GE(scene->mNumMeshes, 1u);
  EXPECT_GT(scene->mMeshes[0]->mNumFaces, 10u);
  // The wall is at y = -1 (3 m ahead of y = -4).
  const auto& v = scene->mMeshes[0]->mVertices[0];
  EXPECT_NEAR(v.y, -1.0, 0.3);

  auto bt = client->Get("/api/v1/map/octomap.bt");
  ASSERT_TRUE(bt);
  EXPECT_EQ(bt->status, 200);
  auto snap = client->Get("/api/v1/map/snapshot");
  ASSERT_TRUE(snap);
  EXPECT_EQ(snap->status, 200);
  EXPECT_EQ(snap->body.rfind("GSTSDF", 0), 0u);
}

TEST_F(GsdRest, PrometheusTextParsesAndEveryDocumentedRouteIsServed) {
  auto prom = client->Get("/metrics");
  ASSERT_TRUE(prom);
  ASSERT_EQ(prom->status, 200);
  const std::regex sample(R"(^[a-zA-Z_:][a-zA-Z0-9_:]* -?[0-9.eE+-]+$)");
  const std::regex comment(R"(^# (HELP|TYPE) [a-zA-Z_:][a-zA-Z0-9_:]* .+$)");
  std::istringstream in(prom->body);
  std::string line;
  int samples = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    EXPECT_TRUE(std::regex_match(line, sample) || std::regex_match(line, comment)) << line;
    samples += line[0] != '#';
  }
  EXPECT_GE(samples, 5);

  const json doc = gsd->get("/api/v1/openapi.json");
  ASSERT_TRUE(doc.contains("paths"));
  for (const auto& [path, ops] : doc["paths"].items()) {
    if (!ops.contains("get") || path == "/api/v1/events") continue;
    std::string url = std::regex_replace(path, std::regex("\\{id\\}"), "7");
    auto res = client->Get(url.c_str());
    ASSERT_TRUE(res) << url;
    // Map exports are valid (empty) files before anything is mapped.
    EXPECT_EQ(res->status, 200) << url << " " << res->body;
  }
}

TEST_F(GsdRest, EventsReachManyOpenStreamsWhilePlainRequestsAreServed) {
  constexpr int kStreams = 6;
  std::atomic<int> got{0};
  std::atomic<bool> done{false};
  std::vector<std::thread> readers;
  for (int i = 0; i < kStreams; ++i) {
    readers.emplace_back([&] {
      httplib::Client c("127.0.0.1", gsd->port());
      c.set_read_timeout(5, 0);
      std::string buf;
      c.Get("/api/v1/events", [&](const char* data, size_t n) {
        buf.append(data, n);
        if (buf.find("event: frame") != std::string::npos) {
          ++got;
          return false;
        }
        return !done.load();
      });
    });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto t0 = std::chrono::steady_clock::now();
  auto st = client->Get("/api/v1/status");
  ASSERT_TRUE(st);
  EXPECT_EQ(st->status, 200);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2));
  auto ok = postFrame(7, meta(1), wallPng(), "image/png", gsd->token);
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  for (int i = 0; i < 100 && got < kStreams; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  done = true;
  for (auto& t : readers) t.join();
  EXPECT_EQ(got, kStreams);
}

// A bare request on a fresh socket: what httplib's client would never send.
std::pair<int, std::string> rawExchange(int port, const std::string& request,
                                        std::chrono::milliseconds* elapsed = nullptr) {
  const auto t0 = std::chrono::steady_clock::now();
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string in;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::send(fd, request.data(), request.size(), MSG_NOSIGNAL) ==
          static_cast<ssize_t>(request.size())) {
    timeval tv{5, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    char buf[4096];
    ssize_t n;
    while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) in.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  if (elapsed) {
    *elapsed = std::chrono::duration_cast<std::chrono::milliseconds>(
        std::chrono::steady_clock::now() - t0);
  }
  const int status = in.size() > 12 ? std::atoi(in.c_str() + 9) : 0;
  const auto body = in.find("\r\n\r\n");
  return {status, body == std::string::npos ? "" : in.substr(body + 4)};
}

TEST_F(GsdRest, PostWithoutABodyAnswersAtOnceAndOnlyDashboardFilesAreServed) {
  std::chrono::milliseconds took{0};
  const auto [status, body] = rawExchange(gsd->port(),
                                          "POST /api/v1/mission/start HTTP/1.1\r\nHost: x\r\n"
                                          "Authorization: Bearer " +
                                              gsd->token + "\r\nConnection: close\r\n\r\n",
                                          &took);
  EXPECT_LT(took, std::chrono::seconds(1));
  EXPECT_NE(status, 0);
  EXPECT_NE(json::parse(body, nullptr, false).value("field", ""), "path") << body;
  EXPECT_EQ(
      rawExchange(gsd->port(), "GET / HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n").first,
      200);
  for (const char* path :
       {"/package.json", "/package-lock.json", "/node_modules/.package-lock.json"}) {
    EXPECT_EQ(client->Get(path)->status, 404) << path;
  }
  const auto nul = rawExchange(
      gsd->port(), "GET /index.html%00.js HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(nul.first, 400);
  EXPECT_EQ(json::parse(nul.second)["field"], "path");
}

// gsd started by hand with the token in a file rather than on its command line.
class GsdTokenFile : public ::testing::Test {
 protected:
  void SetUp() override { dir = tempDir("token"); }
  void TearDown() override {
    proc.kill(SIGKILL);
    fs::remove_all(dir);
  }
  bool startGsd(std::vector<std::string> extra) {
    std::vector<std::string> args = {
        (binDir() / "gsd").string(),
        "--config",
        (sourceDir() / "sim_clients/scenarios/box_small.yaml").string(),
        "--uavs",
        "2",
        "--domain",
        std::to_string(testDomain(97)),
        "--partition",
        "tok-" + std::to_string(::getpid()),
        "--http",
        "127.0.0.1:0",
        "--out",
        (dir / "out").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return proc.start(args, dir / "gsd.log");
  }
  int waitForPort() {
    const std::regex re("listening on http://127.0.0.1:([0-9]+)/");
    for (int i = 0; i < 400 && proc.running(); ++i) {
      std::smatch m;
      const std::string log = proc.log();
      if (std::regex_search(log, m, re)) return std::stoi(m[1]);
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    }
    return -1;
  }
  fs::path dir;
  Process proc;
};

TEST_F(GsdTokenFile, TokenIsReadFromAPrivateFileAndRefusedFromAnOpenOne) {
  const fs::path open = dir / "open-token";
  std::ofstream(open) << "s3cret-from-file\n";
  fs::permissions(open, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                            fs::perms::others_read);
  ASSERT_TRUE(startGsd({"--token-from", open.string()}));
  EXPECT_EQ(proc.wait(std::chrono::seconds(20)), 2) << proc.log();
  EXPECT_NE(proc.log().find("readable by others"), std::string::npos) << proc.log();

  fs::permissions(open, fs::perms::owner_read | fs::perms::owner_write);
  const fs::path out_file = dir / "written-token";
  ASSERT_TRUE(startGsd({"--token-from", open.string(), "--token-file", out_file.string()}));
  const int port = waitForPort();
  ASSERT_GT(port, 0) << proc.log();
  EXPECT_EQ(proc.log().find("s3cret-from-file"), std::string::npos) << "token must not be logged";
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(10, 0);
  auto wrong = c.Post("/api/v1/mission/stop", {{"Authorization", "Bearer it-token"}}, "",
                      "application/json");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 401);
  // A fresh connection: the server closes one after refusing its token (once, under a loaded
  // ctest run, reusing it raced that close).
  httplib::Client c2("127.0.0.1", port);
  c2.set_read_timeout(10, 0);
  auto right = c2.Post("/api/v1/mission/stop", {{"Authorization", "Bearer s3cret-from-file"}}, "",
                       "application/json");
  ASSERT_TRUE(right);
  EXPECT_NE(right->status, 401) << right->body;
  // --token-file is created owner-only from the start.
  struct stat st {};
  ASSERT_EQ(::stat(out_file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  std::ifstream in(out_file);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "s3cret-from-file");
}

}  // namespace
}  // namespace gs::testing
