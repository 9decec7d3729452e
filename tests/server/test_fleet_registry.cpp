// FleetRegistry: validated inputs from many threads, step sync that counts refused frames,
// silent UAVs lost with their clusters returned, and every refusal named and announced.
#include "gs/server/fleet_registry.h"

#include <gtest/gtest.h>

#include "registry_fixtures.h"

namespace gs::server {
namespace {

using test::frame;
using test::hello;

protocol::StepDone ack(uint32_t uav, uint64_t step, uint64_t last_frame_seq) {
  protocol::StepDone d;
  d.uav_id = uav;
  d.step_id = step;
  d.last_frame_seq = last_frame_seq;
  d.state.uav_id = uav;
  d.state.status = protocol::UavStatus::kIdle;
  return d;
}

TEST(FleetRegistry, RefusedHelloIsAnnouncedAndRegistersNobody) {
  EventBus events;
  auto sub = events.subscribe();
  FleetRegistry fleet(&events);
  auto bad = hello(3);
  bad.protocol_version = 999;
  const auto e = fleet.hello(bad);
  ASSERT_TRUE(e);
  EXPECT_EQ(fleet.read([](const UavRegistry& r) { return r.registeredCount(); }), 0u);
  Event ev;
  ASSERT_TRUE(sub->next(ev, std::chrono::milliseconds(100)));
  EXPECT_EQ(ev.type, "uav_refused");
  EXPECT_EQ(nlohmann::json::parse(ev.data)["field"], e->field);
  ASSERT_FALSE(fleet.hello(hello(3)));
  EXPECT_EQ(fleet.read([](const UavRegistry& r) { return r.activeCount(); }), 1u);
}

TEST(FleetRegistry, BoundIdentitiesAdmitOnlyTheCertifiedParticipantForEachId) {
  FleetRegistry fleet(nullptr, 2);
  // GUIDs as Batch::senders gives them: 12 hex digits of certificate prefix, then the rest.
  const std::string uav0 = "8a0102030405", uav1 = "8b0102030405";
  fleet.bindIdentities({{0, uav0}, {1, uav1}});
  // UAV 1's certificate claiming id 0, and an unbound sender (no certificate): refused.
  EXPECT_EQ(fleet.hello(hello(0), uav1 + "aaaaaaaaaaaaaaaaaaaa")->field, "uav_id");
  EXPECT_TRUE(fleet.hello(hello(0), ""));
  EXPECT_EQ(fleet.refusals().hellos, 2u);
  EXPECT_EQ(fleet.read([](const UavRegistry& r) { return r.registeredCount(); }), 0u);
  ASSERT_FALSE(fleet.hello(hello(0), uav0 + "aaaaaaaaaaaaaaaaaaaa"));
  ASSERT_FALSE(fleet.hello(hello(1), uav1 + "bbbbbbbbbbbbbbbbbbbb"));
  // A second process with UAV 0's certificate (same prefix, another GUID) is not the holder.
  protocol::CameraModel cam;
  EXPECT_TRUE(fleet.acceptFrame(frame(0, 1), &cam, uav0 + "cccccccccccccccccccc"));
  EXPECT_FALSE(fleet.acceptFrame(frame(0, 1), &cam, uav0 + "aaaaaaaaaaaaaaaaaaaa"));
  EXPECT_EQ(fleet.refusals().identity, 1u);
}

TEST(FleetRegistry, FramesAreCheckedAgainstTheRegisteredCamera) {
  FleetRegistry fleet(nullptr);
  protocol::CameraModel cam;
  EXPECT_EQ(fleet.acceptFrame(frame(1, 1), &cam)->field, "uav_id");  // never registered
  ASSERT_FALSE(fleet.hello(hello(1)));
  ASSERT_FALSE(fleet.acceptFrame(frame(1, 1), &cam));
  EXPECT_EQ(cam, hello(1).camera);
  auto wrong = frame(1, 2);
  wrong.image.width = 9;
  EXPECT_TRUE(fleet.acceptFrame(wrong, &cam));
  EXPECT_TRUE(fleet.acceptFrame(frame(1, 1), &cam));  // sequence already seen
}

TEST(FleetRegistry, StepCompletesOnAcksAndFramesEvenRefusedOnes) {
  FleetRegistry fleet(nullptr);
  ASSERT_FALSE(fleet.hello(hello(0)));
  ASSERT_FALSE(fleet.hello(hello(1)));
  const auto never = std::chrono::hours(1);
  EXPECT_FALSE(fleet.stepComplete(1, never, FleetRegistry::Clock::now(), "x"));
  ASSERT_FALSE(fleet.stepDone(ack(0, 1, 0)));
  ASSERT_FALSE(fleet.stepDone(ack(1, 1, 2)));  // announces frames up to seq 2
  EXPECT_FALSE(fleet.stepComplete(1, never, FleetRegistry::Clock::now(), "x"));
  protocol::CameraModel cam;
  auto refused = frame(1, 2);
  refused.image.height = 5;
  EXPECT_TRUE(fleet.acceptFrame(refused, &cam));
  // The announced frame arrived (and was refused): nothing is left to wait for.
  EXPECT_TRUE(fleet.stepComplete(1, never, FleetRegistry::Clock::now(), "x"));
  EXPECT_FALSE(fleet.stepComplete(2, never, FleetRegistry::Clock::now(), "x"));
}

TEST(FleetRegistry, SilentUavIsLostAndItsClustersReturnToThePool) {
  EventBus events;
  auto sub = events.subscribe();
  FleetRegistry fleet(&events);
  ASSERT_FALSE(fleet.hello(hello(0)));
  ASSERT_FALSE(fleet.hello(hello(1)));
  fleet.write([](UavRegistry& r) { r.find(1)->clusters = {4, 5}; });
  ASSERT_FALSE(fleet.stepDone(ack(0, 1, 0)));
  // Silence counts from the later of the UAV's last input and when the station started
  // waiting: a UAV is never silent for time the station was not listening.
  const auto later = FleetRegistry::Clock::now() + std::chrono::hours(1);
  EXPECT_FALSE(fleet.stepComplete(1, std::chrono::nanoseconds(0), later, "x"));
  EXPECT_FALSE(fleet.read([](const UavRegistry& r) { return r.find(1)->lost; }));
  EXPECT_FALSE(fleet.stepComplete(1, std::chrono::nanoseconds(0), FleetRegistry::Clock::now(),
                                  "silent at step 1"));
  fleet.read([](const UavRegistry& r) {
    EXPECT_FALSE(r.find(0)->lost);
    EXPECT_TRUE(r.find(1)->lost);
    EXPECT_TRUE(r.find(1)->clusters.empty());
  });
  bool announced = false;
  Event ev;
  while (sub->next(ev, std::chrono::milliseconds(50))) {
    const auto data = nlohmann::json::parse(ev.data);
    if (ev.type == "uav" && data["event"] == "lost") {
      announced = true;
      EXPECT_EQ(data["uav"], 1);
      EXPECT_EQ(data["clusters"], nlohmann::json::array({4, 5}));
      EXPECT_EQ(data["reason"], "silent at step 1");
    }
  }
  EXPECT_TRUE(announced);
  // The lost UAV's inputs change nothing until it says hello again.
  EXPECT_TRUE(fleet.stepDone(ack(1, 2, 0)));
  EXPECT_TRUE(fleet.stepComplete(1, std::chrono::hours(1), FleetRegistry::Clock::now(), "x"));
  ASSERT_FALSE(fleet.hello(hello(1)));
  EXPECT_EQ(fleet.read([](const UavRegistry& r) { return r.activeCount(); }), 2u);
}

TEST(FleetRegistry, OnlyTheMissionsFleetRegisters) {
  FleetRegistry fleet(nullptr, 2);
  ASSERT_FALSE(fleet.hello(hello(1), "p1"));
  const auto ghost = fleet.hello(hello(200), "p200");
  ASSERT_TRUE(ghost);
  EXPECT_EQ(ghost->field, "uav_id");
  EXPECT_NE(ghost->reason.find("not in this mission's fleet"), std::string::npos);
  EXPECT_EQ(fleet.refusals().hellos, 1u);
  EXPECT_EQ(fleet.read([](const UavRegistry& r) { return r.registeredCount(); }), 1u);
}

TEST(FleetRegistry, ASecondParticipantCannotTakeALiveIdOrSpeakForIt) {
  FleetRegistry fleet(nullptr, 1);
  ASSERT_FALSE(fleet.hello(hello(0), "holder"));
  protocol::CameraModel cam;
  ASSERT_FALSE(fleet.acceptFrame(frame(0, 1), &cam, "holder"));
  ASSERT_FALSE(fleet.stepDone(ack(0, 1, 1), "holder"));

  // The impostor's hello is refused, and so is everything it sends for id 0.
  const auto claim = fleet.hello(hello(0), "impostor");
  ASSERT_TRUE(claim);
  EXPECT_NE(claim->reason.find("held by a live participant"), std::string::npos);
  EXPECT_TRUE(fleet.acceptFrame(frame(0, 2), &cam, "impostor"));
  auto moved = ack(0, 2, 1000);
  moved.state.T_W_B.translation = Eigen::Vector3d(9, 9, 9);
  EXPECT_TRUE(fleet.stepDone(moved, "impostor"));
  auto st = moved.state;
  EXPECT_TRUE(fleet.state(st, "impostor"));
  EXPECT_EQ(fleet.refusals().hellos, 1u);
  EXPECT_EQ(fleet.refusals().identity, 3u);
  fleet.read([](const UavRegistry& r) {
    const auto* u = r.find(0);
    EXPECT_EQ(u->identity, "holder");
    EXPECT_EQ(u->registrations, 1u);
    EXPECT_EQ(u->last_step_done, 1u);
    EXPECT_EQ(u->last_frame_seq_announced, 1u);
    EXPECT_EQ(u->last_frame_seq_seen, 1u);
    EXPECT_EQ(u->state.T_W_B.translation, Eigen::Vector3d::Zero());
  });
  // The holder carries on: its next frame is accepted, and a repeated hello changes nothing.
  EXPECT_FALSE(fleet.acceptFrame(frame(0, 2), &cam, "holder"));
  EXPECT_FALSE(fleet.hello(hello(0), "holder"));
  EXPECT_EQ(fleet.read([](const UavRegistry& r) { return r.find(0)->registrations; }), 1u);
}

TEST(FleetRegistry, ALostHolderIsReadmittedAndANewProcessTakesALostIdOver) {
  FleetRegistry fleet(nullptr, 1);
  ASSERT_FALSE(fleet.hello(hello(0), "first"));
  fleet.missionStarted();  // later admissions take their step-sync baseline from their first ack
  fleet.markLost(0, "liveliness lease expired");
  // Liveliness regained (the station or the UAV was only stalled): same participant.
  ASSERT_FALSE(fleet.state(ack(0, 0, 0).state, "first"));
  EXPECT_FALSE(fleet.read([](const UavRegistry& r) { return r.find(0)->lost; }));
  fleet.markLost(0, "liveliness lease expired");
  // Someone else's state does not bring it back; a new process's hello does.
  EXPECT_TRUE(fleet.state(ack(0, 0, 0).state, "second"));
  protocol::CameraModel refused_cam;
  EXPECT_TRUE(fleet.acceptFrame(frame(0, 4), &refused_cam, "second"));  // before admission
  EXPECT_TRUE(fleet.read([](const UavRegistry& r) { return r.find(0)->lost; }));
  ASSERT_FALSE(fleet.hello(hello(0), "second"));
  fleet.read([](const UavRegistry& r) {
    EXPECT_FALSE(r.find(0)->lost);
    EXPECT_EQ(r.find(0)->identity, "second");
  });
  // The frames it numbered before it was admitted never come again: a step does not wait.
  ASSERT_FALSE(fleet.stepDone(ack(0, 1, 4), "second"));
  EXPECT_TRUE(fleet.stepComplete(1, std::chrono::hours(1), FleetRegistry::Clock::now(), "x"));
  protocol::CameraModel cam;
  EXPECT_TRUE(fleet.acceptFrame(frame(0, 5), &cam, "first"));
  EXPECT_FALSE(fleet.acceptFrame(frame(0, 5), &cam, "second"));  // restarted: a fresh window
}

TEST(FleetRegistry, FrameHeadersAreCheckedBeforeTheImage) {
  FleetRegistry fleet(nullptr, 2);
  auto header = [](uint32_t id, uint64_t seq, uint32_t w, uint32_t h, std::string sender) {
    protocol::FrameHeader fh;
    fh.uav_id = id;
    fh.seq = seq;
    fh.width = w;
    fh.height = h;
    fh.samples = uint64_t{w} * h;
    fh.sender = std::move(sender);
    return fh;
  };
  EXPECT_EQ(fleet.precheckFrame(header(0, 1, 8, 6, "p"))->field, "uav_id");  // unregistered
  ASSERT_FALSE(fleet.hello(hello(0), "p"));
  EXPECT_FALSE(fleet.precheckFrame(header(0, 2, 8, 6, "p")));
  EXPECT_TRUE(fleet.precheckFrame(header(0, 3, 8, 6, "q")));  // not the holder
  const auto wrong = fleet.precheckFrame(header(0, 4, 800, 600, "p"));
  ASSERT_TRUE(wrong);
  EXPECT_NE(wrong->reason.find("8x6"), std::string::npos) << wrong->reason;
  // The holder's refused frame still counts for step sync; the stranger's does not.
  fleet.read([](const UavRegistry& r) { EXPECT_EQ(r.find(0)->last_frame_seq_seen, 4u); });
}

TEST(FleetRegistry, DoneAfterTheEndIsNotLost) {
  FleetRegistry fleet(nullptr);
  ASSERT_FALSE(fleet.hello(hello(0)));
  fleet.markDone(0);
  fleet.read([](const UavRegistry& r) {
    EXPECT_FALSE(r.find(0)->lost);
    EXPECT_EQ(r.find(0)->state.status, protocol::UavStatus::kDone);
  });
}

}  // namespace
}  // namespace gs::server
