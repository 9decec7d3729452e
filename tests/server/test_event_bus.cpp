#include "gs/server/event_bus.h"

#include <gtest/gtest.h>

#include <thread>

namespace gs::server {
namespace {

using namespace std::chrono_literals;

TEST(EventBus, DeliversInOrderWithIncreasingIds) {
  EventBus bus;
  auto sub = bus.subscribe();
  bus.publish("a", {{"n", 1}});
  bus.publish("b", {{"n", 2}});
  Event e1, e2;
  ASSERT_TRUE(sub->next(e1, 100ms));
  ASSERT_TRUE(sub->next(e2, 100ms));
  EXPECT_EQ(e1.type, "a");
  EXPECT_EQ(e2.type, "b");
  EXPECT_LT(e1.id, e2.id);
  EXPECT_EQ(nlohmann::json::parse(e2.data)["n"], 2);
  Event none;
  EXPECT_FALSE(sub->next(none, 10ms));
}

TEST(EventBus, ReplaysHistoryAfterLastEventId) {
  EventBus bus;
  const auto first = bus.publish("x", {{"i", 0}});
  bus.publish("x", {{"i", 1}});
  bus.publish("x", {{"i", 2}});
  auto sub = bus.subscribe(first);
  Event e;
  ASSERT_TRUE(sub->next(e, 10ms));
  EXPECT_EQ(nlohmann::json::parse(e.data)["i"], 1);
  ASSERT_TRUE(sub->next(e, 10ms));
  EXPECT_EQ(nlohmann::json::parse(e.data)["i"], 2);
  EXPECT_FALSE(sub->next(e, 10ms));
}

TEST(EventBus, SlowReaderLosesOldestAndIsTold) {
  EventBus bus(EventBus::Config{.history = 4, .subscriber_queue = 3});
  auto sub = bus.subscribe();
  for (int i = 0; i < 10; ++i) bus.publish("x", {{"i", i}});
  EXPECT_EQ(sub->dropped(), 7u);
  Event e;
  ASSERT_TRUE(sub->next(e, 10ms));
  EXPECT_EQ(nlohmann::json::parse(e.data)["i"], 7);
  EXPECT_EQ(bus.history().size(), 4u);
}

TEST(EventBus, CloseWakesBlockedReader) {
  EventBus bus;
  auto sub = bus.subscribe();
  std::thread t([&] {
    std::this_thread::sleep_for(20ms);
    bus.closeAll();
  });
  Event e;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(sub->next(e, 5s));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  t.join();
  EXPECT_EQ(bus.subscriberCount(), 0u);
}

TEST(EventBus, SseFramingHasIdTypeAndData) {
  Event e{42, "plan", R"({"uav":1})"};
  EXPECT_EQ(e.toSse(), "id: 42\nevent: plan\ndata: {\"uav\":1}\n\n");
}

}  // namespace
}  // namespace gs::server
