#include "http_session.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <exception>
#include <limits>

namespace gs::server::httpd {

namespace {

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

void Session::waitForRequest() {
  if (buffer_.size() > 0) return readHead();
  arm(api_->config_.idle_timeout);
  socket_.async_read_some(buffer_.prepare(4096),
                          [self = shared_from_this()](beast::error_code ec, size_t n) {
                            if (ec) return self->close();
                            self->buffer_.commit(n);
                            self->readHead();
                          });
}

void Session::readHead() {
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

void Session::onHead(beast::error_code ec) {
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

void Session::readBody() {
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

void Session::runHandler() {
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

void Session::reply(Reply r, bool close_after, size_t discard) {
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

void Session::lingerClose(size_t left) {
  beast::error_code ignored;
  socket_.shutdown(tcp::socket::shutdown_send, ignored);
  if (buffer_.size() >= left) return close();
  left -= buffer_.size();
  buffer_.consume(buffer_.size());
  arm(std::chrono::milliseconds(5000));
  drain(left);
}

void Session::drain(size_t left) {
  if (closed_) return;
  auto scratch = std::make_shared<std::array<char, 65536>>();
  socket_.async_read_some(
      net::buffer(*scratch, std::min(scratch->size(), left)),
      [self = shared_from_this(), scratch, left](beast::error_code ec, size_t n) {
        if (ec || n >= left) return self->close();
        self->drain(left - n);
      });
}

void Session::close() {
  if (closed_.exchange(true)) return;
  beast::error_code ignored;
  timer_.cancel();
  socket_.shutdown(tcp::socket::shutdown_both, ignored);
  socket_.close(ignored);
  if (subscription) api_->events_->unsubscribe(subscription);
  if (counted_stream_) --api_->streams_;
  counted_stream_ = false;
}

}  // namespace gs::server::httpd
