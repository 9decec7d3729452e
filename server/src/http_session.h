#pragma once
// One client connection of the REST front end: reads a head, routes it, reads the body only if
// the route wants it (and the client may), answers, and waits for the next request; or becomes
// an event stream (http_events.cpp).

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "http_internal.h"

namespace gs::server::httpd {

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
  void sendEvents(std::string text);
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

  void waitForRequest();
  void readHead();
  void onHead(beast::error_code ec);
  void readBody();
  void runHandler();
  // Writes the answer; `close_after` with `discard` > 0 swallows that much unread body first.
  void reply(Reply r, bool close_after, size_t discard);
  // Half-closes, then reads and drops up to `left` bytes (an unread body) for a short while,
  // so the client sees the answer rather than a reset; then closes.
  void lingerClose(size_t left);
  void drain(size_t left);

  void startEvents();
  void writeEvents();
  // An event stream's client has nothing more to say: any read completing means it left
  // (or is sending garbage, which ends the stream too).
  void watchForClose();

 public:
  void close();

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

}  // namespace gs::server::httpd
