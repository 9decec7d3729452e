// Which route a request head takes (and whether it needs the token, a body, a worker), and the
// OpenAPI document of the routes.
#include <fstream>
#include <iterator>
#include <map>

#include "http_internal.h"
#include "http_multipart.h"

namespace gs::server {

namespace httpd {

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
      {"post", "/api/v1/mission/start", "Start the mission now (no body needed)",
       "application/json", true},
      {"post", "/api/v1/mission/stop", "Abort the mission (no body needed)", "application/json",
       true},
      {"post", "/api/v1/uavs/{id}/frames",
       "Upload a depth frame: multipart with part 'meta' (JSON pose) and part 'depth' "
       "(16-bit PNG, or raw uint16 with content type application/octet-stream)",
       "application/json", true},
  };
  return docs;
}

}  // namespace httpd

using namespace httpd;

namespace {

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

HttpApi::Impl::Routed HttpApi::Impl::route(const RequestInfo& req) {
  Routed out;
  auto answer = [&](Reply r) {
    out.kind = Kind::kReply;
    out.reply = std::move(r);
    return out;
  };
  auto plain = [&](std::function<Reply(const RequestInfo&)> fn) {
    out.kind = Kind::kPlain;
    out.handler = std::move(fn);
    return out;
  };
  const std::string& p = req.path;
  if (p.empty() || p[0] != '/') return answer(errorReply(400, "path", "bad request target"));
  const bool get = req.method == "GET" || req.method == "HEAD";
  const bool post = req.method == "POST";

  auto authorise = [&]() -> std::optional<Reply> {
    if (const int wait = throttle_.blockedFor(req.peer); wait > 0) {
      Reply r = errorReply(429, "Authorization", "too many failed tokens; retry later");
      r.headers.emplace_back("Retry-After", std::to_string(wait));
      return r;
    }
    const std::string prefix = "Bearer ";
    if (req.authorization.rfind(prefix, 0) != 0 ||
        !tokenMatches(req.authorization.substr(prefix.size()), config_.token)) {
      throttle_.failed(req.peer);
      Reply r =
          errorReply(401, "Authorization",
                     req.authorization.empty() ? "missing bearer token" : "wrong bearer token");
      r.headers.emplace_back("WWW-Authenticate", "Bearer");
      return r;
    }
    return std::nullopt;
  };

  using Fn = std::function<json(MissionService*)>;
  static const std::map<std::string, Fn> kJsonGets = {
      {"/api/v1/status", [](MissionService* m) { return m->status(); }},
      {"/api/v1/uavs", [](MissionService* m) { return m->uavs(); }},
      {"/api/v1/ises", [](MissionService* m) { return m->ises(); }},
      {"/api/v1/viewpoints", [](MissionService* m) { return m->viewpoints(); }},
      {"/api/v1/clusters", [](MissionService* m) { return m->clusters(); }},
      {"/api/v1/plan", [](MissionService* m) { return m->plan(); }},
      {"/api/v1/metrics", [](MissionService* m) { return m->metrics(); }},
      {"/api/v1/openapi.json", [](MissionService*) { return HttpApi::openApi(); }},
  };
  using BinFn = std::function<std::string(MissionService*)>;
  static const std::map<std::string, BinFn> kBinaryGets = {
      {"/api/v1/mesh.ply", [](MissionService* m) { return m->meshPly(); }},
      {"/api/v1/map/octomap.bt", [](MissionService* m) { return m->octomapBt(); }},
      {"/api/v1/map/snapshot", [](MissionService* m) { return m->mapSnapshot(); }},
  };

  MissionService* mission = mission_;
  const bool is_uav = p.rfind("/api/v1/uavs/", 0) == 0;
  const std::string rest = is_uav ? p.substr(13) : "";
  const bool is_frames = is_uav && rest.size() > 7 &&
                         rest.compare(rest.size() - 7, 7, "/frames") == 0 &&
                         rest.find('/') == rest.size() - 7;
  const bool is_one_uav = is_uav && !rest.empty() && rest.find('/') == std::string::npos;

  if (auto it = kJsonGets.find(p); it != kJsonGets.end()) {
    if (!get) return answer(errorReply(405, "method", "use GET"));
    Fn fn = it->second;
    return plain([fn, mission](const RequestInfo&) { return jsonReply(fn(mission)); });
  }
  if (auto it = kBinaryGets.find(p); it != kBinaryGets.end()) {
    if (!get) return answer(errorReply(405, "method", "use GET"));
    BinFn fn = it->second;
    return plain([fn, mission](const RequestInfo&) {
      auto body = fn(mission);
      if (body.empty()) return errorReply(500, "map", "map export failed");
      return Reply{200, "application/octet-stream", std::move(body), {}};
    });
  }
  if (p == "/metrics") {
    if (!get) return answer(errorReply(405, "method", "use GET"));
    return plain([mission](const RequestInfo&) {
      return Reply{200, "text/plain; version=0.0.4", mission->prometheusMetrics(), {}};
    });
  }
  if (p == "/api/v1/events") {
    if (!get) return answer(errorReply(405, "method", "use GET"));
    out.kind = Kind::kEvents;
    return out;
  }
  if (is_one_uav) {
    if (!get) return answer(errorReply(405, "method", "use GET"));
    const auto id = parseId(rest);
    if (!id) return answer(errorReply(400, "id", "UAV id must be a non-negative integer"));
    const int uid = *id;
    return plain([mission, uid](const RequestInfo&) {
      const auto uav = mission->uav(uid);
      if (!uav) return errorReply(404, "id", "no UAV " + std::to_string(uid));
      return jsonReply(*uav);
    });
  }
  if (p == "/api/v1/mission/start" || p == "/api/v1/mission/stop") {
    if (!post) return answer(errorReply(405, "method", "use POST"));
    if (auto refused = authorise()) return answer(std::move(*refused));
    const bool start = p == "/api/v1/mission/start";
    return plain([mission, start](const RequestInfo&) {
      if (auto e = start ? mission->startMission() : mission->stopMission()) return errorReply(*e);
      return jsonReply(mission->status());
    });
  }
  if (is_frames) {
    if (!post) return answer(errorReply(405, "method", "use POST"));
    if (auto refused = authorise()) return answer(std::move(*refused));
    const auto id = parseId(rest.substr(0, rest.size() - 7));
    if (!id) return answer(errorReply(400, "id", "UAV id must be a non-negative integer"));
    const auto boundary = multipartBoundary(req.content_type);
    if (!boundary) {
      return answer(
          errorReply(400, "body", "expected multipart/form-data with parts 'meta' and 'depth'"));
    }
    const int uid = *id;
    const std::string b = *boundary;
    return plain(
        [mission, uid, b](const RequestInfo& r) { return uploadFrame(mission, uid, b, r); });
  }
  if (p.rfind("/api/", 0) == 0) return answer(errorReply(404, "path", "no such route"));
  // Anything else is one of the dashboard's files, or nothing.
  if (!get) return answer(errorReply(405, "method", "use GET"));
  std::string why;
  const auto file = static_files_.lookup(p, &why);
  if (!file)
    return answer(errorReply(why.empty() ? 404 : 400, "path", why.empty() ? "no such file" : why));
  StaticFiles::Entry entry = *file;
  return plain([entry](const RequestInfo&) {
    std::ifstream in(entry.path, std::ios::binary);
    std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof()) return errorReply(404, "path", "no such file");
    return Reply{200, entry.content_type, std::move(body), {}};
  });
}

json HttpApi::openApi() {
  json paths = json::object();
  for (const auto& r : routeDocs()) {
    json op = {
        {"summary", r.summary},
        {"responses",
         {{"200", {{"description", "OK"}, {"content", {{r.content_type, json::object()}}}}},
          {"400", {{"description", "Bad request: {error, field}"}}},
          {"404", {{"description", "Unknown resource: {error, field}"}}},
          {"503", {{"description", "Too many connections or event streams; Retry-After"}}}}}};
    if (r.needs_token) {
      op["security"] = json::array({json{{"bearer", json::array()}}});
      op["responses"]["401"] = {{"description", "Missing or wrong bearer token"}};
      op["responses"]["413"] = {{"description", "Request body too large"}};
      op["responses"]["429"] = {
          {"description", "Too many failed tokens from this address; Retry-After"}};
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

}  // namespace gs::server
