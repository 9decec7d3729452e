#pragma once
// REST + server-sent events under /api/v1/ (cpp-httplib), the Prometheus text at /metrics and
// the dashboard's static files at /. Writes need "Authorization: Bearer TOKEN".

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "gs/server/event_bus.h"
#include "gs/server/mission_service.h"

namespace httplib {
class Server;
}

namespace gs::server {

struct HttpConfig {
  std::string host = "127.0.0.1";
  int port = 8080;                    // 0 = pick a free port (see HttpApi::port())
  std::string token;                  // bearer token for writes; must not be empty
  size_t max_body_bytes = 16u << 20;  // larger request bodies get 413
  int threads = 16;                   // worker threads; SSE streams use at most threads - 4
  std::string static_dir;             // dashboard files served at /, empty = none
};

class HttpApi {
 public:
  HttpApi(HttpConfig config, MissionService* mission, EventBus* events);
  ~HttpApi();
  HttpApi(const HttpApi&) = delete;
  HttpApi& operator=(const HttpApi&) = delete;

  // Binds and serves on a background thread; false (with `error`) if the address is taken.
  bool start(std::string* error);
  void stop();
  int port() const { return port_; }

  // The OpenAPI 3 document describing every route served here.
  static nlohmann::json openApi();

 private:
  void registerRoutes();

  HttpConfig config_;
  MissionService* mission_;
  EventBus* events_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  int port_ = 0;
  std::atomic<int> open_streams_{0};
  std::atomic<bool> stopping_{false};
};

}  // namespace gs::server
