#include "gs/server/http_api.h"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <functional>
#include <vector>

#include "gs/server/frame_upload.h"

namespace gs::server {
namespace {

using nlohmann::json;

void sendJson(httplib::Response& res, const json& body, int status = 200) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

void sendError(httplib::Response& res, int status, const std::string& field,
               const std::string& reason) {
  sendJson(res, json{{"error", reason}, {"field", field}}, status);
}

void sendError(httplib::Response& res, const ApiError& e) {
  sendError(res, e.http_status, e.field, e.reason);
}

// Compares in time independent of where the strings differ, so response timing does not
// leak how much of a guessed token was right.
bool constantTimeEquals(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

struct RouteDoc {
  const char* method;
  const char* path;  // OpenAPI form, {id} for parameters
  const char* summary;
  const char* content_type;
  bool needs_token;
};

// The single list of routes: registration below and the OpenAPI document both read it.
const std::vector<RouteDoc>& routeDocs() {
  static const std::vector<RouteDoc> docs = {
      {"get", "/api/v1/status", "Mission state, sim time, counts", "application/json", false},
      {"get", "/api/v1/uavs", "Every UAV's state", "application/json", false},
      {"get", "/api/v1/uavs/{id}", "One UAV's state", "application/json", false},
      {"get", "/api/v1/ises", "Current incomplete surface elements", "application/json", false},
      {"get", "/api/v1/viewpoints", "Viewpoints and clusters of the last round", "application/json",
       false},
      {"get", "/api/v1/clusters", "Clusters of the last round: gain, viewpoints, UAV",
       "application/json", false},
      {"get", "/api/v1/plan", "Each UAV's assigned path", "application/json", false},
      {"get", "/api/v1/metrics", "Mission metrics (metrics.json keys)", "application/json", false},
      {"get", "/api/v1/mesh.ply", "Reconstructed mesh, binary PLY", "application/octet-stream",
       false},
      {"get", "/api/v1/map/octomap.bt", "Occupied/free voxels as an OctoMap binary tree",
       "application/octet-stream", false},
      {"get", "/api/v1/map/snapshot", "Serialized TSDF layer (versioned, checksummed)",
       "application/octet-stream", false},
      {"get", "/api/v1/events", "Server-sent event stream of mission events", "text/event-stream",
       false},
      {"get", "/api/v1/openapi.json", "This document", "application/json", false},
      {"get", "/metrics", "Prometheus text exposition", "text/plain", false},
      {"post", "/api/v1/mission/start", "Start the mission now", "application/json", true},
      {"post", "/api/v1/mission/stop", "Abort the mission", "application/json", true},
      {"post", "/api/v1/uavs/{id}/frames",
       "Upload a depth frame: multipart with part 'meta' (JSON pose) and part 'depth' "
       "(16-bit PNG, or raw uint16 with content type application/octet-stream)",
       "application/json", true},
  };
  return docs;
}

std::optional<int> parseId(const std::string& s) {
  if (s.empty() || s.size() > 6) return std::nullopt;
  int v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  return v;
}

}  // namespace

HttpApi::HttpApi(HttpConfig config, MissionService* mission, EventBus* events)
    : config_(std::move(config)),
      mission_(mission),
      events_(events),
      server_(std::make_unique<httplib::Server>()) {
  registerRoutes();
}

HttpApi::~HttpApi() { stop(); }

json HttpApi::openApi() {
  json paths = json::object();
  for (const auto& r : routeDocs()) {
    json op = {{"summary", r.summary},
               {"responses",
                {{"200", {{"description", "OK"}, {"content", {{r.content_type, json::object()}}}}},
                 {"400", {{"description", "Bad request: {error, field}"}}},
                 {"404", {{"description", "Unknown resource: {error, field}"}}}}}};
    if (r.needs_token) {
      op["security"] = json::array({json{{"bearer", json::array()}}});
      op["responses"]["401"] = {{"description", "Missing or wrong bearer token"}};
      op["responses"]["413"] = {{"description", "Request body too large"}};
    }
    if (std::string(r.path).find("{id}") != std::string::npos) {
      op["parameters"] = json::array({json{
          {"name", "id"}, {"in", "path"}, {"required", true}, {"schema", {{"type", "integer"}}}}});
    }
    paths[r.path][r.method] = op;
  }
  return json{
      {"openapi", "3.0.3"},
      {"info", {{"title", "gsd ground station API"}, {"version", "1"}}},
      {"components", {{"securitySchemes", {{"bearer", {{"type", "http"}, {"scheme", "bearer"}}}}}}},
      {"paths", paths}};
}

void HttpApi::registerRoutes() {
  auto& svr = *server_;
  svr.set_payload_max_length(config_.max_body_bytes);
  const int threads = std::max(config_.threads, 6);
  svr.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };

  svr.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return;
    const std::string reason = res.status == 413   ? "request body too large"
                               : res.status == 404 ? "no such route"
                                                   : "HTTP " + std::to_string(res.status);
    sendError(res, res.status, res.status == 413 ? "body" : "path", reason);
  });
  svr.set_exception_handler(
      [](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
        std::string what = "internal error";
        try {
          if (ep) std::rethrow_exception(ep);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        spdlog::error("http {} {}: {}", req.method, req.path, what);
        sendError(res, 500, "", what);
      });

  auto authorized = [this](const httplib::Request& req, httplib::Response& res) {
    const auto header = req.get_header_value("Authorization");
    const std::string prefix = "Bearer ";
    if (header.rfind(prefix, 0) != 0 ||
        !constantTimeEquals(header.substr(prefix.size()), config_.token)) {
      res.set_header("WWW-Authenticate", "Bearer");
      sendError(res, 401, "Authorization",
                header.empty() ? "missing bearer token" : "wrong bearer token");
      return false;
    }
    return true;
  };

  auto getJson = [&svr](const char* path, std::function<json()> fn) {
    svr.Get(path, [fn](const httplib::Request&, httplib::Response& res) { sendJson(res, fn()); });
  };
  getJson("/api/v1/status", [this] { return mission_->status(); });
  getJson("/api/v1/uavs", [this] { return mission_->uavs(); });
  getJson("/api/v1/ises", [this] { return mission_->ises(); });
  getJson("/api/v1/viewpoints", [this] { return mission_->viewpoints(); });
  getJson("/api/v1/clusters", [this] { return mission_->clusters(); });
  getJson("/api/v1/plan", [this] { return mission_->plan(); });
  getJson("/api/v1/metrics", [this] { return mission_->metrics(); });
  getJson("/api/v1/openapi.json", [] { return openApi(); });

  svr.Get(R"(/api/v1/uavs/([^/]+))", [this](const httplib::Request& req, httplib::Response& res) {
    const auto id = parseId(req.matches[1]);
    if (!id) return sendError(res, 400, "id", "UAV id must be a non-negative integer");
    const auto uav = mission_->uav(*id);
    if (!uav) return sendError(res, 404, "id", "no UAV " + std::to_string(*id));
    sendJson(res, *uav);
  });

  auto getBinary = [&svr](const char* path, const char* type, std::function<std::string()> fn) {
    svr.Get(path, [fn, type](const httplib::Request&, httplib::Response& res) {
      auto body = fn();
      if (body.empty()) return sendError(res, 500, "map", "map export failed");
      res.set_content(std::move(body), type);
    });
  };
  getBinary("/api/v1/mesh.ply", "application/octet-stream", [this] { return mission_->meshPly(); });
  getBinary("/api/v1/map/octomap.bt", "application/octet-stream",
            [this] { return mission_->octomapBt(); });
  getBinary("/api/v1/map/snapshot", "application/octet-stream",
            [this] { return mission_->mapSnapshot(); });

  svr.Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(mission_->prometheusMetrics(), "text/plain; version=0.0.4");
  });

  svr.Get("/api/v1/events", [this, threads](const httplib::Request& req, httplib::Response& res) {
    // Leave workers for plain requests however many dashboards are watching.
    const int max_streams = threads - 4;
    if (open_streams_.fetch_add(1) >= max_streams) {
      open_streams_.fetch_sub(1);
      return sendError(res, 503, "events",
                       "too many open event streams (" + std::to_string(max_streams) + ")");
    }
    uint64_t last_id = 0;
    if (req.has_header("Last-Event-ID")) {
      try {
        last_id = std::stoull(req.get_header_value("Last-Event-ID"));
      } catch (const std::exception&) {
        last_id = 0;
      }
    }
    auto sub = events_->subscribe(last_id);
    res.set_header("Cache-Control", "no-cache");
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, sub](size_t, httplib::DataSink& sink) {
          Event ev;
          if (stopping_) return false;
          std::string chunk;
          if (sub->next(ev, std::chrono::milliseconds(1000))) {
            chunk = ev.toSse();
          } else {
            chunk = ": keep-alive\n\n";  // lets both ends notice a dead connection
          }
          if (stopping_ || !sink.is_writable()) return false;
          return sink.write(chunk.data(), chunk.size());
        },
        [this, sub](bool) {
          events_->unsubscribe(sub);
          open_streams_.fetch_sub(1);
        });
  });

  svr.Post("/api/v1/mission/start",
           [this, authorized](const httplib::Request& req, httplib::Response& res) {
             if (!authorized(req, res)) return;
             if (auto e = mission_->startMission()) return sendError(res, *e);
             sendJson(res, mission_->status());
           });
  svr.Post("/api/v1/mission/stop",
           [this, authorized](const httplib::Request& req, httplib::Response& res) {
             if (!authorized(req, res)) return;
             if (auto e = mission_->stopMission()) return sendError(res, *e);
             sendJson(res, mission_->status());
           });

  svr.Post(R"(/api/v1/uavs/([^/]+)/frames)",
           [this, authorized](const httplib::Request& req, httplib::Response& res) {
             if (!authorized(req, res)) return;
             const auto id = parseId(req.matches[1]);
             if (!id) return sendError(res, 400, "id", "UAV id must be a non-negative integer");
             if (!req.is_multipart_form_data()) {
               return sendError(res, 400, "body",
                                "expected multipart/form-data with parts 'meta' and 'depth'");
             }
             if (!req.has_file("meta")) return sendError(res, 400, "meta", "missing part");
             if (!req.has_file("depth")) return sendError(res, 400, "depth", "missing part");
             FrameUpload up;
             up.uav_id = *id;
             up.meta_json = req.get_file_value("meta").content;
             const auto depth = req.get_file_value("depth");
             up.depth_bytes = depth.content;
             up.depth_is_png = depth.content_type != "application/octet-stream";
             protocol::CameraModel camera;
             if (auto e = mission_->uploadCamera(*id, &camera)) return sendError(res, *e);
             protocol::DepthFrame frame;
             if (auto e = decodeFrameUpload(up, camera, &frame)) return sendError(res, *e);
             json summary;
             if (auto e = mission_->submitFrame(std::move(frame), &summary)) {
               return sendError(res, *e);
             }
             sendJson(res, summary);
           });

  if (!config_.static_dir.empty()) {
    if (!svr.set_mount_point("/", config_.static_dir)) {
      spdlog::warn("dashboard directory '{}' not found; / will answer 404", config_.static_dir);
    }
  }
}

bool HttpApi::start(std::string* error) {
  if (config_.token.empty()) {
    if (error) *error = "refusing to serve without a bearer token";
    return false;
  }
  if (config_.port == 0) {
    port_ = server_->bind_to_any_port(config_.host);
  } else {
    port_ = server_->bind_to_port(config_.host, config_.port) ? config_.port : -1;
  }
  if (port_ <= 0) {
    if (error) {
      *error = "cannot bind http://" + config_.host + ":" + std::to_string(config_.port);
    }
    return false;
  }
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  return true;
}

void HttpApi::stop() {
  stopping_ = true;
  if (events_) events_->closeAll();
  if (server_) server_->stop();
  if (thread_.joinable()) thread_.join();
}

}  // namespace gs::server
