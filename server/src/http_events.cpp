// Server-sent events: a session turned event stream, and the one thread that feeds every
// stream from its EventBus subscription.
#include <algorithm>
#include <array>
#include <cstdio>

#include "http_session.h"

namespace gs::server {

namespace httpd {

void Session::sendEvents(std::string text) {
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

void Session::startEvents() {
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

void Session::writeEvents() {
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

void Session::watchForClose() {
  auto scratch = std::make_shared<std::array<char, 256>>();
  socket_.async_read_some(net::buffer(*scratch), [self = shared_from_this(), scratch](
                                                     beast::error_code, size_t) { self->close(); });
}

}  // namespace httpd

using namespace httpd;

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

}  // namespace gs::server
