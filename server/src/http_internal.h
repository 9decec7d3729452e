#pragma once
// What the parts of the REST front end share (http_api.cpp: listening and lifecycle;
// http_session.cpp: one connection; http_events.cpp: server-sent events; http_routes.cpp:
// routes and the OpenAPI document; http_upload.cpp: frame uploads; http_auth.cpp: tokens).
// Internal to gs_server: the public interface is gs/server/http_api.h.

// <utility> before Boost.Asio: its awaitable.hpp uses std::exchange without including it.
#include <utility>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "gs/server/event_bus.h"
#include "gs/server/http_api.h"
#include "gs/server/mission_service.h"
#include "static_files.h"

namespace gs::server {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = net::ip::tcp;

namespace httpd {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

// What a handler answers.
struct Reply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

inline Reply jsonReply(const json& body, int status = 200) {
  return {status, "application/json", body.dump(), {}};
}

inline Reply errorReply(int status, const std::string& field, const std::string& reason) {
  return jsonReply(json{{"error", reason}, {"field", field}}, status);
}

inline Reply errorReply(const ApiError& e) { return errorReply(e.http_status, e.field, e.reason); }

// What a parsed request head tells the router.
struct RequestInfo {
  std::string method;  // "GET", "HEAD", "POST", ...
  std::string path;    // without the query
  std::string peer;    // client address, for throttling and logs
  std::string authorization, content_type, last_event_id;
  std::string body;
};

struct RouteDoc {
  const char* method;
  const char* path;  // OpenAPI form, {id} for parameters
  const char* summary;
  const char* content_type;
  bool needs_token;
};

// The single list of routes: dispatch (HttpApi::Impl::route) and the OpenAPI document both
// read it.
const std::vector<RouteDoc>& routeDocs();

// POST /api/v1/uavs/{id}/frames once the route has authorised it and found the multipart
// boundary (on a worker, with the body): the parts decoded against the UAV's registered camera
// and the frame submitted.
Reply uploadFrame(MissionService* mission, int uav_id, const std::string& boundary,
                  const RequestInfo& req);

// Equal-time comparison over fixed-length digests: neither where a guess differs nor how long
// the token is shows in the answer's timing.
bool tokenMatches(const std::string& given, const std::string& token);

// Failed tokens per client address; an address over the limit is refused until its window
// ends, whatever token it sends. Bounded: the oldest windows go first when it is full.
class AuthThrottle {
 public:
  AuthThrottle(int limit, std::chrono::milliseconds window) : limit_(limit), window_(window) {}

  // Seconds the address must wait, or 0 if it may try a token.
  int blockedFor(const std::string& addr);
  void failed(const std::string& addr);

 private:
  static constexpr size_t kMaxEntries = 4096;
  struct Entry {
    int failures = 0;
    Clock::time_point window_end;
  };
  void prune(Clock::time_point now);
  const int limit_;
  const std::chrono::milliseconds window_;
  std::mutex mutex_;
  std::unordered_map<std::string, Entry> entries_;
};

class Session;

}  // namespace httpd

class HttpApi::Impl {
 public:
  Impl(HttpConfig config, MissionService* mission, EventBus* events)
      : config_(std::move(config)),
        mission_(mission),
        events_(events),
        throttle_(config_.auth_failures, config_.auth_window) {}

  ~Impl() { stop(); }

  bool start(std::string* error);
  void stop();

  // Routing, in the order a request meets it. `route` runs on the I/O thread with the head
  // only and decides how the request goes on; `handle` runs on a worker with the body.
  enum class Kind { kPlain, kEvents, kReply };
  struct Routed {
    Kind kind = Kind::kReply;
    httpd::Reply reply;  // kReply: the answer, given before any body is read
    std::function<httpd::Reply(const httpd::RequestInfo&)> handler;  // kPlain
  };
  Routed route(const httpd::RequestInfo& req);

  void registerStream(std::shared_ptr<httpd::Session> s);
  void pumpEvents();

  HttpConfig config_;
  MissionService* mission_;
  EventBus* events_;
  httpd::AuthThrottle throttle_;
  StaticFiles static_files_;
  std::atomic<int> connections_{0};
  std::atomic<int> streams_{0};
  std::atomic<bool> stopping_{false};
  int port_ = 0;
  int max_connections_ = 0;

  std::mutex streams_mutex_;
  std::vector<std::shared_ptr<httpd::Session>> stream_sessions_;
  std::mutex pump_mutex_;
  std::condition_variable pump_cv_;
  std::thread pump_thread_;

  // Destroyed first: whatever sessions the loops still hold go while the above are alive.
  std::unique_ptr<net::thread_pool> workers_;
  std::unique_ptr<net::io_context> ioc_;
  std::unique_ptr<tcp::acceptor> acceptor_;
  std::vector<std::thread> io_threads_;

 private:
  void accept();
};

}  // namespace gs::server
