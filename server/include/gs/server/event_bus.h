#pragma once
// Fan-out of mission events (state changes, frames integrated, plans, UAV lost, ...) to
// server-sent-event streams. Publishing never blocks on a slow reader: each subscriber has a
// bounded queue, and a reader that falls behind loses its oldest events and is told so.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gs::server {

struct Event {
  uint64_t id = 0;   // strictly increasing, starts at 1; SSE "id:" and Last-Event-ID
  std::string type;  // SSE "event:" name, e.g. "mission", "frame", "plan", "uav"
  std::string data;  // one JSON document (no newlines)

  // The event in text/event-stream framing.
  std::string toSse() const;
};

class EventBus {
 public:
  struct Config {
    size_t history = 512;            // events kept for replay to late subscribers
    size_t subscriber_queue = 2048;  // per-stream backlog before the oldest are dropped
  };

  class Subscription {
   public:
    // Waits up to `timeout` for the next event; false on timeout or after close().
    bool next(Event& out, std::chrono::milliseconds timeout);
    // Events this reader lost because it fell behind.
    uint64_t dropped() const;
    void close();

   private:
    friend class EventBus;
    mutable std::mutex mutex_;
    std::condition_variable cv_;
    std::deque<Event> queue_;
    size_t capacity_ = 0;
    uint64_t dropped_ = 0;
    bool closed_ = false;
  };

  EventBus() : EventBus(Config{}) {}
  explicit EventBus(Config config);
  ~EventBus();

  uint64_t publish(const std::string& type, const nlohmann::json& data);

  // Replays the kept history after `last_event_id` (0 = none), then delivers live events.
  std::shared_ptr<Subscription> subscribe(uint64_t last_event_id = 0);
  void unsubscribe(const std::shared_ptr<Subscription>& sub);

  size_t subscriberCount() const;
  std::vector<Event> history() const;
  // Closes every subscription (daemon shutdown), so blocked readers return.
  void closeAll();

 private:
  Config config_;
  mutable std::mutex mutex_;
  uint64_t next_id_ = 1;
  std::deque<Event> history_;
  std::vector<std::shared_ptr<Subscription>> subscribers_;
};

}  // namespace gs::server
