#include "gs/server/http_api.h"

#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/socket.h>

#include <algorithm>

#include "http_internal.h"
#include "http_session.h"

namespace gs::server {

using namespace httpd;

namespace {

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

}  // namespace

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

}  // namespace gs::server
