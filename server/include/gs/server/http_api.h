#pragma once
// REST + server-sent events under /api/v1/, the Prometheus text at /metrics and the
// dashboard's static files at /. Writes need "Authorization: Bearer TOKEN".
//
// Event-driven (Boost.Beast on Asio): a socket costs a few kilobytes, not a thread, so open
// event streams, slow clients and uploads cannot starve plain requests. Every request's
// headers are authorised before any of its body is read; every body is bounded, chunked or
// not; headers, idle keep-alive, bodies and writes each have a deadline; connections and event
// streams are capped (503 with Retry-After beyond the cap); failed tokens are throttled per
// client address (429 with Retry-After). Handlers that call the mission run on a small worker
// pool, off the I/O threads.

#include <chrono>
#include <memory>
#include <string>

#include "gs/server/event_bus.h"
#include "gs/server/mission_service.h"

namespace gs::server {

struct HttpConfig {
  std::string host = "127.0.0.1";
  int port = 8080;                                // 0 = pick a free port (see HttpApi::port())
  std::string token;                              // bearer token for writes; must not be empty
  size_t max_body_bytes = 16u << 20;              // larger request bodies (chunked or not) get 413
  size_t max_header_bytes = 16u << 10;            // larger request heads get 431
  int threads = 8;                                // workers running the handlers (mission calls)
  int io_threads = 2;                             // threads doing the socket I/O
  int max_connections = 1000;                     // beyond: 503 + Retry-After, closed at once
  int max_event_streams = 256;                    // open /api/v1/events beyond: 503 + Retry-After
  std::chrono::milliseconds idle_timeout{30000};  // keep-alive wait for a next request
  std::chrono::milliseconds header_timeout{10000};  // first byte to end of headers
  std::chrono::milliseconds body_timeout{60000};    // end of headers to end of body
  std::chrono::milliseconds write_timeout{30000};   // one response (or event batch) written
  int auth_failures = 10;                           // failed tokens per address per window...
  std::chrono::milliseconds auth_window{60000};     // ...before 429 until the window ends
  std::string static_dir;                           // dashboard files served at /, empty = none
};

class HttpApi {
 public:
  HttpApi(HttpConfig config, MissionService* mission, EventBus* events);
  ~HttpApi();
  HttpApi(const HttpApi&) = delete;
  HttpApi& operator=(const HttpApi&) = delete;

  // Binds and serves on background threads; false (with `error`) if the address is taken.
  bool start(std::string* error);
  void stop();
  int port() const;

  // The OpenAPI 3 document describing every route served here.
  static nlohmann::json openApi();

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace gs::server
