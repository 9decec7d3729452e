#include "gs/server/event_bus.h"

#include <algorithm>

namespace gs::server {

std::string Event::toSse() const {
  return "id: " + std::to_string(id) + "\nevent: " + type + "\ndata: " + data + "\n\n";
}

EventBus::EventBus(Config config) : config_(config) {}

EventBus::~EventBus() { closeAll(); }

uint64_t EventBus::publish(const std::string& type, const nlohmann::json& data) {
  std::vector<std::shared_ptr<Subscription>> subs;
  Event ev;
  {
    std::lock_guard lock(mutex_);
    ev.id = next_id_++;
    ev.type = type;
    ev.data = data.dump();  // dump() without indent never emits a newline
    history_.push_back(ev);
    while (history_.size() > config_.history) history_.pop_front();
    subs = subscribers_;
  }
  for (auto& s : subs) {
    {
      std::lock_guard lock(s->mutex_);
      if (s->closed_) continue;
      s->queue_.push_back(ev);
      while (s->queue_.size() > s->capacity_) {
        s->queue_.pop_front();
        ++s->dropped_;
      }
    }
    s->cv_.notify_one();
  }
  return ev.id;
}

std::shared_ptr<EventBus::Subscription> EventBus::subscribe(uint64_t last_event_id) {
  auto sub = std::make_shared<Subscription>();
  sub->capacity_ = std::max<size_t>(1, config_.subscriber_queue);
  std::lock_guard lock(mutex_);
  for (const auto& ev : history_) {
    if (ev.id > last_event_id) sub->queue_.push_back(ev);
  }
  while (sub->queue_.size() > sub->capacity_) sub->queue_.pop_front();
  subscribers_.push_back(sub);
  return sub;
}

void EventBus::unsubscribe(const std::shared_ptr<Subscription>& sub) {
  if (!sub) return;
  sub->close();
  std::lock_guard lock(mutex_);
  subscribers_.erase(std::remove(subscribers_.begin(), subscribers_.end(), sub),
                     subscribers_.end());
}

size_t EventBus::subscriberCount() const {
  std::lock_guard lock(mutex_);
  return subscribers_.size();
}

std::vector<Event> EventBus::history() const {
  std::lock_guard lock(mutex_);
  return {history_.begin(), history_.end()};
}

void EventBus::closeAll() {
  std::vector<std::shared_ptr<Subscription>> subs;
  {
    std::lock_guard lock(mutex_);
    subs.swap(subscribers_);
  }
  for (auto& s : subs) s->close();
}

bool EventBus::Subscription::next(Event& out, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  if (!cv_.wait_for(lock, timeout, [&] { return closed_ || !queue_.empty(); })) return false;
  if (queue_.empty()) return false;
  out = std::move(queue_.front());
  queue_.pop_front();
  return true;
}

uint64_t EventBus::Subscription::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

void EventBus::Subscription::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  cv_.notify_all();
}

}  // namespace gs::server
