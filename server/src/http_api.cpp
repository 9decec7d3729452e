#include "gs/server/http_api.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/socket.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <vector>

#include "gs/server/frame_upload.h"
#include "http_multipart.h"
#include "static_files.h"

namespace gs::server {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = net::ip::tcp;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

// What a handler answers.
struct Reply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

Reply jsonReply(const json& body, int status = 200) {
  return {status, "application/json", body.dump(), {}};
}

Reply errorReply(int status, const std::string& field, const std::string& reason) {
  return jsonReply(json{{"error", reason}, {"field", field}}, status);
}

Reply errorReply(const ApiError& e) { return errorReply(e.http_status, e.field, e.reason); }

// Equal-time comparison over fixed-length digests: neither where a guess differs nor how long
// the token is shows in the answer's timing.
bool tokenMatches(const std::string& given, const std::string& token) {
  unsigned char a[EVP_MAX_MD_SIZE], b[EVP_MAX_MD_SIZE];
  unsigned int na = 0, nb = 0;
  if (EVP_Digest(given.data(), given.size(), a, &na, EVP_sha256(), nullptr) != 1 ||
      EVP_Digest(token.data(), token.size(), b, &nb, EVP_sha256(), nullptr) != 1 || na != nb) {
    return false;
  }
  return CRYPTO_memcmp(a, b, na) == 0;
}

struct RouteDoc {
  const char* method;
  const char* path;  // OpenAPI form, {id} for parameters
  const char* summary;
  const char* content_type;
  bool needs_token;
};

// The single list of routes: dispatch below and the OpenAPI document both read it.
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

std::optional<int> parseId(const std::string& s) {
  if (s.empty() || s.size() > 6) return std::nullopt;
  int v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  return v;
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// A canned answer for a socket the server will not serve at all (connection cap).
std::string cannedResponse(int status, const std::string& field, const std::string& reason,
                           int retry_after_s) {
  const std::string body = json{{"error", reason}, {"field", field}}.dump();
  return "HTTP/1.1 " + std::to_string(status) + " " +
         std::string(http::obsolete_reason(static_cast<http::status>(status))) +
         "\r\nContent-Type: application/json\r\nRetry-After: " + std::to_string(retry_after_s) +
         "\r\nConnection: close\r\nContent-Length: " + std::to_string(body.size()) + "\r\n\r\n" +
         body;
}

// Failed tokens per client address; an address over the limit is refused until its window
// ends, whatever token it sends. Bounded: the oldest windows go first when it is full.
class AuthThrottle {
 public:
  AuthThrottle(int limit, std::chrono::milliseconds window) : limit_(limit), window_(window) {}

  // Seconds the address must wait, or 0 if it may try a token.
  int blockedFor(const std::string& addr) {
    std::lock_guard lock(mutex_);
    auto it = entries_.find(addr);
    if (it == entries_.end()) return 0;
    const auto now = Clock::now();
    if (now >= it->second.window_end) {
      entries_.erase(it);
      return 0;
    }
    if (it->second.failures < limit_) return 0;
    return 1 + static_cast<int>(
                   std::chrono::duration_cast<std::chrono::seconds>(it->second.window_end - now)
                       .count());
  }
  void failed(const std::string& addr) {
    std::lock_guard lock(mutex_);
    const auto now = Clock::now();
    if (entries_.size() >= kMaxEntries && !entries_.count(addr)) prune(now);
    auto& e = entries_[addr];
    if (e.failures == 0 || now >= e.window_end) {
      e.failures = 0;
      e.window_end = now + window_;
    }
    ++e.failures;
  }

 private:
  static constexpr size_t kMaxEntries = 4096;
  struct Entry {
    int failures = 0;
    Clock::time_point window_end;
  };
  void prune(Clock::time_point now) {
    for (auto it = entries_.begin(); it != entries_.end();) {
      it = now >= it->second.window_end ? entries_.erase(it) : std::next(it);
    }
    while (entries_.size() >= kMaxEntries) {
      auto oldest = entries_.begin();
      for (auto it = entries_.begin(); it != entries_.end(); ++it) {
        if (it->second.window_end < oldest->second.window_end) oldest = it;
      }
      entries_.erase(oldest);
    }
  }
  const int limit_;
  const std::chrono::milliseconds window_;
  std::mutex mutex_;
  std::unordered_map<std::string, Entry> entries_;
};

class Session;

}  // namespace

// What a parsed request head tells the router.
struct RequestInfo {
  std::string method;  // "GET", "HEAD", "POST", ...
  std::string path;    // without the query
  std::string peer;    // client address, for throttling and logs
  std::string authorization, content_type, last_event_id;
  std::string body;
};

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
    Reply reply;  // kReply: the answer, given before any body is read
    std::function<Reply(const RequestInfo&)> handler;  // kPlain
  };
  Routed route(const RequestInfo& req);

  void registerStream(std::shared_ptr<Session> s);
  void pumpEvents();

  HttpConfig config_;
  MissionService* mission_;
  EventBus* events_;
  AuthThrottle throttle_;
  StaticFiles static_files_;
  std::atomic<int> connections_{0};
  std::atomic<int> streams_{0};
  std::atomic<bool> stopping_{false};
  int port_ = 0;
  int max_connections_ = 0;

  std::mutex streams_mutex_;
  std::vector<std::shared_ptr<Session>> stream_sessions_;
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

namespace {

// One client connection: reads a head, routes it, reads the body only if the route wants it
// (and the client may), answers, and waits for the next request; or becomes an event stream.
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(HttpApi::Impl* api, tcp::socket socket, std::string peer)
      : api_(api),
        socket_(std::move(socket)),
        timer_(socket_.get_executor()),
        peer_(std::move(peer)),
        buffer_(api->config_.max_header_bytes + (64u << 10)) {}
  ~Session() { --api_->connections_; }

  void start() { waitForRequest(); }

  // Event stream: queues text for the client (on the session's strand).
  void sendEvents(std::string text) {
    if (closed_) return;
    if (sse_out_.size() > kMaxEventBacklog) return close();  // a reader that stopped reading
    const auto size = text.size();
    char hex[20];
    std::snprintf(hex, sizeof hex, "%zx\r\n", size);
    sse_out_ += hex;
    sse_out_ += text;
    sse_out_ += "\r\n";
    if (!writing_) writeEvents();
  }
  bool closed() const { return closed_.load(); }
  auto executor() { return socket_.get_executor(); }

  std::shared_ptr<EventBus::Subscription> subscription;  // set before the pump sees it
  Clock::time_point last_event_write = Clock::now();     // the pump thread's alone

 private:
  static constexpr size_t kMaxEventBacklog = 4u << 20;
  static constexpr size_t kUnauthorisedDiscard = 1u << 20;
  static constexpr size_t kOversizeDiscard = 64u << 20;

  void arm(std::chrono::milliseconds d) {
    timer_.expires_after(d);
    timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (!ec) self->close();
    });
  }
  void disarm() { timer_.cancel(); }

  void waitForRequest() {
    if (buffer_.size() > 0) return readHead();
    arm(api_->config_.idle_timeout);
    socket_.async_read_some(buffer_.prepare(4096),
                            [self = shared_from_this()](beast::error_code ec, size_t n) {
                              if (ec) return self->close();
                              self->buffer_.commit(n);
                              self->readHead();
                            });
  }

  void readHead() {
    req_ = RequestInfo{};
    parser_.emplace();
    parser_->header_limit(static_cast<uint32_t>(api_->config_.max_header_bytes));
    // Content-Length is checked after authorisation. (Not boost::none: Boost 1.74 compares a
    // Content-Length against an empty limit as if it were exceeded.)
    parser_->body_limit(std::numeric_limits<std::uint64_t>::max());
    arm(api_->config_.header_timeout);
    http::async_read_header(
        socket_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, size_t) { self->onHead(ec); });
  }

  void onHead(beast::error_code ec) {
    disarm();
    if (closed_) return;
    if (ec == http::error::header_limit) {
      return reply(errorReply(431, "headers", "request headers too large"), true, 0);
    }
    if (ec == http::error::end_of_stream || ec == net::error::eof ||
        ec == net::error::operation_aborted || ec == beast::error::timeout) {
      return close();
    }
    if (ec) return reply(errorReply(400, "request", "malformed request: " + ec.message()), true, 0);

    const auto& h = parser_->get();
    req_ = RequestInfo{};
    req_.method = std::string(h.method_string());
    const std::string target(h.target());
    req_.path = target.substr(0, target.find('?'));
    req_.peer = peer_;
    req_.authorization = std::string(h[http::field::authorization]);
    req_.content_type = std::string(h[http::field::content_type]);
    req_.last_event_id = std::string(h["Last-Event-ID"]);
    keep_alive_ = parser_->keep_alive();
    const bool has_body = !parser_->is_done();
    const auto declared = parser_->content_length();
    // How much of an unread body to swallow before closing, so the client can read the answer.
    const size_t discard =
        declared ? std::min<size_t>(*declared, kUnauthorisedDiscard) : kUnauthorisedDiscard;

    auto routed = api_->route(req_);
    if (routed.kind == HttpApi::Impl::Kind::kReply) {
      return reply(std::move(routed.reply), has_body, has_body ? discard : 0);
    }
    if (routed.kind == HttpApi::Impl::Kind::kEvents) return startEvents();

    handler_ = std::move(routed.handler);
    if (!has_body) return runHandler();
    if (declared && *declared > api_->config_.max_body_bytes) {
      return reply(errorReply(413, "body", "request body too large"), true,
                   *declared <= kOversizeDiscard ? *declared : kUnauthorisedDiscard);
    }
    parser_->body_limit(api_->config_.max_body_bytes);
    if (lower(std::string(h[http::field::expect])) == "100-continue") {
      auto cont = std::make_shared<std::string>("HTTP/1.1 100 Continue\r\n\r\n");
      arm(api_->config_.write_timeout);
      net::async_write(socket_, net::buffer(*cont),
                       [self = shared_from_this(), cont](beast::error_code ec, size_t) {
                         self->disarm();
                         if (ec) return self->close();
                         self->readBody();
                       });
      return;
    }
    readBody();
  }

  void readBody() {
    arm(api_->config_.body_timeout);
    http::async_read(socket_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, size_t) {
                       self->disarm();
                       if (self->closed_) return;
                       if (ec == http::error::body_limit) {
                         return self->reply(errorReply(413, "body", "request body too large"), true,
                                            kUnauthorisedDiscard);
                       }
                       if (ec) return self->close();
                       self->req_.body = std::move(self->parser_->get().body());
                       self->runHandler();
                     });
  }

  void runHandler() {
    net::post(*api_->workers_, [self = shared_from_this()] {
      Reply r;
      try {
        r = self->handler_(self->req_);
      } catch (const std::exception& e) {
        spdlog::error("http {} {}: {}", self->req_.method, self->req_.path, e.what());
        r = errorReply(500, "", e.what());
      }
      net::post(self->socket_.get_executor(),
                [self, r = std::move(r)]() mutable { self->reply(std::move(r), false, 0); });
    });
  }

  // Writes the answer; `close_after` with `discard` > 0 swallows that much unread body first.
  void reply(Reply r, bool close_after, size_t discard) {
    if (closed_) return;
    if (!keep_alive_) close_after = true;
    auto res = std::make_shared<http::response<http::string_body>>();
    res->version(11);
    res->result(static_cast<unsigned>(r.status));
    res->set(http::field::server, "gsd");
    res->set(http::field::content_type, r.content_type);
    for (const auto& [k, v] : r.headers) res->set(k, v);
    res->keep_alive(!close_after);
    const bool head = req_.method == "HEAD";
    res->body() = std::move(r.body);
    res->prepare_payload();
    if (head) res->body().clear();  // Content-Length stays that of the GET
    arm(api_->config_.write_timeout);
    http::async_write(
        socket_, *res,
        [self = shared_from_this(), res, close_after, discard](beast::error_code ec, size_t) {
          self->disarm();
          if (ec) return self->close();
          if (close_after) return self->lingerClose(discard);
          self->waitForRequest();
        });
  }

  // Half-closes, then reads and drops up to `left` bytes (an unread body) for a short while,
  // so the client sees the answer rather than a reset; then closes.
  void lingerClose(size_t left) {
    beast::error_code ignored;
    socket_.shutdown(tcp::socket::shutdown_send, ignored);
    if (buffer_.size() >= left) return close();
    left -= buffer_.size();
    buffer_.consume(buffer_.size());
    arm(std::chrono::milliseconds(5000));
    drain(left);
  }
  void drain(size_t left) {
    if (closed_) return;
    auto scratch = std::make_shared<std::array<char, 65536>>();
    socket_.async_read_some(
        net::buffer(*scratch, std::min(scratch->size(), left)),
        [self = shared_from_this(), scratch, left](beast::error_code ec, size_t n) {
          if (ec || n >= left) return self->close();
          self->drain(left - n);
        });
  }

  void startEvents() {
    if (api_->streams_.fetch_add(1) >= api_->config_.max_event_streams) {
      --api_->streams_;
      Reply r = errorReply(
          503, "events",
          "too many open event streams (" + std::to_string(api_->config_.max_event_streams) + ")");
      r.headers.emplace_back("Retry-After", "5");
      return reply(std::move(r), false, 0);
    }
    counted_stream_ = true;
    uint64_t last_id = 0;
    try {
      if (!req_.last_event_id.empty()) last_id = std::stoull(req_.last_event_id);
    } catch (const std::exception&) {
      last_id = 0;
    }
    subscription = api_->events_->subscribe(last_id);
    sse_out_ =
        "HTTP/1.1 200 OK\r\nServer: gsd\r\nContent-Type: text/event-stream\r\n"
        "Cache-Control: no-cache\r\nTransfer-Encoding: chunked\r\n\r\n";
    writeEvents();
    watchForClose();
    api_->registerStream(shared_from_this());
  }

  void writeEvents() {
    writing_ = true;
    sse_inflight_ = std::move(sse_out_);
    sse_out_.clear();
    arm(api_->config_.write_timeout);
    net::async_write(socket_, net::buffer(sse_inflight_),
                     [self = shared_from_this()](beast::error_code ec, size_t) {
                       self->writing_ = false;
                       self->disarm();
                       if (ec) return self->close();
                       if (!self->sse_out_.empty()) self->writeEvents();
                     });
  }

  // An event stream's client has nothing more to say: any read completing means it left
  // (or is sending garbage, which ends the stream too).
  void watchForClose() {
    auto scratch = std::make_shared<std::array<char, 256>>();
    socket_.async_read_some(
        net::buffer(*scratch),
        [self = shared_from_this(), scratch](beast::error_code, size_t) { self->close(); });
  }

 public:
  void close() {
    if (closed_.exchange(true)) return;
    beast::error_code ignored;
    timer_.cancel();
    socket_.shutdown(tcp::socket::shutdown_both, ignored);
    socket_.close(ignored);
    if (subscription) api_->events_->unsubscribe(subscription);
    if (counted_stream_) --api_->streams_;
    counted_stream_ = false;
  }

 private:
  HttpApi::Impl* api_;
  tcp::socket socket_;
  net::steady_timer timer_;
  std::string peer_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  RequestInfo req_;
  std::function<Reply(const RequestInfo&)> handler_;
  bool keep_alive_ = true;
  std::atomic<bool> closed_{false};
  bool counted_stream_ = false;
  bool writing_ = false;
  std::string sse_out_, sse_inflight_;
};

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
    return plain([mission, uid, b](const RequestInfo& r) {
      std::vector<MultipartPart> parts;
      if (auto e = parseMultipart(r.body, b, &parts)) return errorReply(400, "body", *e);
      const MultipartPart* meta = nullptr;
      const MultipartPart* depth = nullptr;
      for (const auto& part : parts) {
        if (part.name == "meta" && !meta) meta = &part;
        if (part.name == "depth" && !depth) depth = &part;
      }
      if (!meta) return errorReply(400, "meta", "missing part");
      if (!depth) return errorReply(400, "depth", "missing part");
      FrameUpload up;
      up.uav_id = uid;
      up.meta_json = meta->content;
      up.depth_bytes = depth->content;
      up.depth_is_png = depth->content_type != "application/octet-stream";
      protocol::CameraModel camera;
      if (auto e = mission->uploadCamera(uid, &camera)) return errorReply(*e);
      protocol::DepthFrame frame;
      if (auto e = decodeFrameUpload(up, camera, &frame)) return errorReply(*e);
      json summary;
      if (auto e = mission->submitFrame(std::move(frame), &summary)) return errorReply(*e);
      return jsonReply(summary);
    });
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

void HttpApi::Impl::registerStream(std::shared_ptr<Session> s) {
  {
    std::lock_guard lock(streams_mutex_);
    stream_sessions_.push_back(std::move(s));
  }
  pump_cv_.notify_one();
}

// One thread moves events from every stream's subscription to its socket: a stream costs a
// queue, not a thread. Events arrive within one tick; idle streams get a keep-alive comment
// each second, so both ends notice a dead connection.
void HttpApi::Impl::pumpEvents() {
  constexpr auto kTick = std::chrono::milliseconds(20);
  constexpr auto kKeepAlive = std::chrono::seconds(1);
  std::vector<std::shared_ptr<Session>> sessions;
  while (!stopping_) {
    {
      std::unique_lock lock(pump_mutex_);
      pump_cv_.wait_for(lock, kTick, [this] { return stopping_.load(); });
    }
    if (stopping_) break;
    {
      std::lock_guard lock(streams_mutex_);
      stream_sessions_.erase(std::remove_if(stream_sessions_.begin(), stream_sessions_.end(),
                                            [](const auto& s) { return s->closed(); }),
                             stream_sessions_.end());
      sessions = stream_sessions_;
    }
    const auto now = Clock::now();
    for (auto& s : sessions) {
      std::string text;
      Event ev;
      for (int n = 0; n < 256 && s->subscription->next(ev, std::chrono::milliseconds(0)); ++n) {
        text += ev.toSse();
      }
      if (text.empty()) {
        if (now - s->last_event_write < kKeepAlive) continue;
        text = ": keep-alive\n\n";
      }
      s->last_event_write = now;
      net::post(s->executor(),
                [s, text = std::move(text)]() mutable { s->sendEvents(std::move(text)); });
    }
    sessions.clear();
  }
}

void HttpApi::Impl::accept() {
  acceptor_->async_accept(net::make_strand(*ioc_), [this](beast::error_code ec,
                                                          tcp::socket socket) {
    if (stopping_) return;
    if (ec) {
      // Out of descriptors, most likely: let some close before trying again.
      if (ec != net::error::operation_aborted) {
        spdlog::warn("http accept: {}", ec.message());
        auto t = std::make_shared<net::steady_timer>(*ioc_, std::chrono::milliseconds(50));
        t->async_wait([this, t](beast::error_code) { accept(); });
      }
      return;
    }
    if (connections_.fetch_add(1) >= max_connections_) {
      --connections_;
      static const std::string busy = cannedResponse(503, "connections", "too many connections", 5);
      ::send(socket.native_handle(), busy.data(), busy.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
      beast::error_code ignored;
      socket.shutdown(tcp::socket::shutdown_both, ignored);
      socket.close(ignored);
    } else {
      beast::error_code pe;
      const auto remote = socket.remote_endpoint(pe);
      std::string peer = pe ? std::string("?") : remote.address().to_string();
      socket.set_option(tcp::no_delay(true), pe);
      std::make_shared<Session>(this, std::move(socket), std::move(peer))->start();
    }
    accept();
  });
}

bool HttpApi::Impl::start(std::string* error) {
  if (config_.token.empty()) {
    if (error) *error = "refusing to serve without a bearer token";
    return false;
  }
  if (!config_.static_dir.empty()) {
    std::string why;
    if (!static_files_.load(config_.static_dir, &why)) {
      spdlog::warn("dashboard directory '{}': {}; / will answer 404", config_.static_dir, why);
    }
  }
  // Sockets need descriptors: take the hard limit if the soft one cannot hold the cap.
  rlimit lim{};
  max_connections_ = std::max(1, config_.max_connections);
  if (::getrlimit(RLIMIT_NOFILE, &lim) == 0) {
    const rlim_t want = static_cast<rlim_t>(max_connections_) + 256;
    if (lim.rlim_cur != RLIM_INFINITY && lim.rlim_cur < want) {
      lim.rlim_cur = lim.rlim_max == RLIM_INFINITY ? want : std::min(want, lim.rlim_max);
      ::setrlimit(RLIMIT_NOFILE, &lim);
      ::getrlimit(RLIMIT_NOFILE, &lim);
    }
    if (lim.rlim_cur != RLIM_INFINITY && lim.rlim_cur < want) {
      max_connections_ = std::max<int>(16, static_cast<int>(lim.rlim_cur) - 256);
      spdlog::warn("http: {} descriptors allow only {} connections", lim.rlim_cur,
                   max_connections_);
    }
  }
  ioc_ = std::make_unique<net::io_context>(std::max(1, config_.io_threads));
  workers_ = std::make_unique<net::thread_pool>(std::max(1, config_.threads));
  beast::error_code ec;
  const auto addr =
      net::ip::make_address(config_.host == "localhost" ? "127.0.0.1" : config_.host, ec);
  if (ec) {
    if (error)
      *error = "cannot bind http://" + config_.host + ":" + std::to_string(config_.port) +
               ": not an IP address";
    return false;
  }
  acceptor_ = std::make_unique<tcp::acceptor>(*ioc_);
  const tcp::endpoint ep(addr, static_cast<unsigned short>(config_.port));
  acceptor_->open(ep.protocol(), ec);
  if (!ec) acceptor_->set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) acceptor_->bind(ep, ec);
  if (!ec) acceptor_->listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    if (error) {
      *error = "cannot bind http://" + config_.host + ":" + std::to_string(config_.port) + ": " +
               ec.message();
    }
    acceptor_.reset();
    return false;
  }
  port_ = acceptor_->local_endpoint().port();
  accept();
  for (int i = 0; i < std::max(1, config_.io_threads); ++i) {
    io_threads_.emplace_back([this] { ioc_->run(); });
  }
  pump_thread_ = std::thread([this] { pumpEvents(); });
  return true;
}

void HttpApi::Impl::stop() {
  if (stopping_.exchange(true)) return;
  if (events_) events_->closeAll();
  pump_cv_.notify_all();
  if (pump_thread_.joinable()) pump_thread_.join();
  if (ioc_) {
    net::post(*ioc_, [this] {
      beast::error_code ignored;
      if (acceptor_) acceptor_->close(ignored);
    });
    ioc_->stop();
  }
  for (auto& t : io_threads_) t.join();
  io_threads_.clear();
  if (workers_) workers_->join();
  {
    std::lock_guard lock(streams_mutex_);
    stream_sessions_.clear();
  }
  acceptor_.reset();
  workers_.reset();
  ioc_.reset();  // the sessions still queued in it go now
}

HttpApi::HttpApi(HttpConfig config, MissionService* mission, EventBus* events)
    : impl_(std::make_unique<Impl>(std::move(config), mission, events)) {}

HttpApi::~HttpApi() { stop(); }

bool HttpApi::start(std::string* error) { return impl_->start(error); }

void HttpApi::stop() { impl_->stop(); }

int HttpApi::port() const { return impl_->port_; }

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
