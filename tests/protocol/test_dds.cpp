// DDS transport over the loopback-only config, on a domain and partition unique to this
// process so that parallel runs never mix.

#include "gs/protocol/dds.h"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <map>

#include <chrono>
#include <thread>

#include "sample_messages.h"

namespace gs::protocol {
namespace {

using namespace gs::protocol::testing;
using namespace std::chrono_literals;

DdsConfig testConfig() {
  DdsConfig c;
  c.domain_id = domainIdFromPid();
  c.partition = "gs-test-" + std::to_string(getpid());
  c.liveliness_lease = 1000ms;
  return c;
}

std::shared_ptr<Participant> participant(const DdsConfig& c = testConfig()) {
  auto p = Participant::create(c);
  EXPECT_TRUE(p.ok()) << p.error().message();
  return p.ok() ? *p : nullptr;
}

// Takes until `count` messages arrived or the timeout passed.
template <typename Msg>
Batch<Msg> receive(Reader<Msg>& reader, size_t count, std::chrono::milliseconds timeout) {
  Batch<Msg> all;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (all.messages.size() + all.rejected.size() < count &&
         std::chrono::steady_clock::now() < deadline) {
    reader.waitForData(50ms);
    Batch<Msg> b = reader.take();
    for (auto& m : b.messages) all.messages.push_back(std::move(m));
    for (auto& w : b.senders) all.senders.push_back(std::move(w));
    for (auto& e : b.rejected) all.rejected.push_back(std::move(e));
    for (auto g : b.gone) all.gone.push_back(g);
  }
  return all;
}

template <typename Msg>
void expectDelivered(const Msg& message) {
  auto a = participant();
  auto b = participant();
  ASSERT_TRUE(a && b);
  auto reader = Reader<Msg>::create(b);
  ASSERT_TRUE(reader.ok()) << reader.error().message();
  auto writer = Writer<Msg>::create(a);
  ASSERT_TRUE(writer.ok()) << writer.error().message();
  ASSERT_TRUE(writer->waitForReaders(1, 5s));
  ASSERT_FALSE(writer->write(message));
  Batch<Msg> got = receive(*reader, 1, 5s);
  ASSERT_EQ(got.messages.size(), 1u) << topicName<Msg>();
  EXPECT_TRUE(got.rejected.empty());
  EXPECT_EQ(got.messages[0], message);
}

TEST(Dds, EveryTopicDeliversBetweenTwoParticipants) {
  expectDelivered(sampleHello());
  expectDelivered(sampleFrame(64, 48));
  expectDelivered(sampleState());
  expectDelivered(samplePath(30));
  expectDelivered(sampleMission());
  expectDelivered(sampleTick());
  expectDelivered(sampleStepDone());
}

TEST(Dds, WaitSetWakesOnAnyOfItsReaders) {
  auto station = participant();
  auto uav = participant();
  ASSERT_TRUE(station && uav);
  auto hellos = Reader<UavHello>::create(station);
  auto steps = Reader<StepDone>::create(station);
  ASSERT_TRUE(hellos.ok() && steps.ok());
  auto inputs = WaitSet::create(station);
  ASSERT_TRUE(inputs.ok()) << inputs.error().message();
  ASSERT_FALSE(inputs->attach(*hellos));
  ASSERT_FALSE(inputs->attach(*steps));
  EXPECT_FALSE(inputs->wait(50ms));  // nothing pending
  auto writer = Writer<StepDone>::create(uav);
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE(writer->waitForReaders(1, 5s));
  ASSERT_FALSE(writer->write(sampleStepDone()));
  // The second reader's sample wakes it, long before the timeout.
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(inputs->wait(5s));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  EXPECT_EQ(steps->take().messages.size(), 1u);
  EXPECT_FALSE(inputs->wait(50ms));  // taken: nothing pending again
}

TEST(Dds, EachMessageNamesTheParticipantThatWroteIt) {
  auto a = participant();
  auto b = participant();
  auto c = participant();
  ASSERT_TRUE(a && b && c);
  auto reader = Reader<UavState>::create(c);
  auto wa = Writer<UavState>::create(a);
  auto wa2 = Writer<UavState>::create(a);  // a second writer of the same participant
  auto wb = Writer<UavState>::create(b);
  ASSERT_TRUE(reader.ok() && wa.ok() && wa2.ok() && wb.ok());
  ASSERT_TRUE(wa->waitForReaders(1, 5s) && wa2->waitForReaders(1, 5s) && wb->waitForReaders(1, 5s));
  UavState s = sampleState();
  ASSERT_FALSE(wa->write(s));
  s.uav_id = 2;
  ASSERT_FALSE(wa2->write(s));
  s.uav_id = 3;
  ASSERT_FALSE(wb->write(s));
  Batch<UavState> got = receive(*reader, 3, 5s);
  ASSERT_EQ(got.messages.size(), 3u);
  ASSERT_EQ(got.senders.size(), 3u);
  std::map<uint32_t, std::string> by_uav;
  for (size_t i = 0; i < 3; ++i) by_uav[got.messages[i].uav_id] = got.senders[i];
  EXPECT_EQ(by_uav[1].size(), 32u);  // a 16-byte GUID in hex
  EXPECT_EQ(by_uav[1], by_uav[2]);   // same participant, different writers
  EXPECT_NE(by_uav[1], by_uav[3]);
}

TEST(Dds, FramesAreRefusedByTheirHeaderBeforeTheImageIsCopied) {
  auto a = participant();
  auto b = participant();
  ASSERT_TRUE(a && b);
  auto reader = Reader<DepthFrame>::create(b);
  auto writer = Writer<DepthFrame>::create(a);
  ASSERT_TRUE(reader.ok() && writer.ok());
  std::vector<FrameHeader> seen;
  reader->setFramePrecheck([&seen](const FrameHeader& h) -> Status {
    seen.push_back(h);
    if (h.uav_id != 2) return makeError("uav_id", "UAV " + std::to_string(h.uav_id) + " unknown");
    if (h.width != 64) return makeError("image.width", "not the registered camera");
    return std::nullopt;
  });
  ASSERT_TRUE(writer->waitForReaders(1, 5s));
  DepthFrame ok = sampleFrame(64, 48);
  DepthFrame ghost = ok;
  ghost.uav_id = 9;
  DepthFrame other_camera = sampleFrame(32, 48);
  ASSERT_FALSE(writer->write(ok));
  ASSERT_FALSE(writer->write(ghost));
  ASSERT_FALSE(writer->write(other_camera));
  Batch<DepthFrame> got = receive(*reader, 3, 5s);
  ASSERT_EQ(got.messages.size(), 1u);
  EXPECT_EQ(got.messages[0], ok);
  ASSERT_EQ(got.rejected.size(), 2u);
  EXPECT_EQ(got.rejected[0].field, "uav_id");
  EXPECT_EQ(got.rejected[1].field, "image.width");
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen[0].samples, 64u * 48u);
  EXPECT_EQ(seen[0].sender.size(), 32u);
}

TEST(Dds, WriterValidatesBeforeSending) {
  auto a = participant();
  ASSERT_TRUE(a);
  auto writer = Writer<DepthFrame>::create(a);
  ASSERT_TRUE(writer.ok());
  DepthFrame f = sampleFrame(8, 8);
  f.image.depth_mm.resize(10);
  Status e = writer->write(f);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->field, "image.depth_mm");
}

TEST(Dds, ReaderRejectsInvalidSamplesNamingTheField) {
  DdsConfig loose = testConfig();
  loose.limits.max_uav_id = 100000;  // this writer lets through what the station refuses
  auto a = participant(loose);
  auto b = participant();
  ASSERT_TRUE(a && b);
  auto reader = Reader<StepDone>::create(b);
  auto writer = Writer<StepDone>::create(a);
  ASSERT_TRUE(reader.ok() && writer.ok());
  ASSERT_TRUE(writer->waitForReaders(1, 5s));
  StepDone out_of_limits{5000, 1, 0, {}};
  out_of_limits.state.uav_id = 5000;
  ASSERT_FALSE(writer->write(out_of_limits));
  Batch<StepDone> got = receive(*reader, 1, 5s);
  ASSERT_EQ(got.rejected.size(), 1u);
  EXPECT_TRUE(got.messages.empty());
  EXPECT_EQ(got.rejected[0].field, "uav_id");
}

TEST(Dds, PlansReachLateJoiningReaders) {
  auto a = participant();
  auto b = participant();
  ASSERT_TRUE(a && b);
  auto writer = Writer<PathAssignment>::create(a);
  ASSERT_TRUE(writer.ok());
  PathAssignment old_plan = samplePath(3);
  PathAssignment plan_uav4 = samplePath(6);
  plan_uav4.plan_id = old_plan.plan_id + 1;
  PathAssignment plan_uav5 = samplePath(2);
  plan_uav5.uav_id = 5;
  ASSERT_FALSE(writer->write(old_plan));
  ASSERT_FALSE(writer->write(plan_uav4));  // replaces the old plan: keep-last 1 per UAV
  ASSERT_FALSE(writer->write(plan_uav5));
  auto reader = Reader<PathAssignment>::create(b);
  ASSERT_TRUE(reader.ok());
  Batch<PathAssignment> got = receive(*reader, 2, 5s);
  ASSERT_EQ(got.messages.size(), 2u);
  std::this_thread::sleep_for(200ms);
  EXPECT_TRUE(reader->take().messages.empty());  // the replaced plan never arrives
  for (const PathAssignment& p : got.messages) {
    EXPECT_EQ(p, p.uav_id == 4 ? plan_uav4 : plan_uav5);
  }
}

TEST(Dds, DepartedStateWriterIsReportedGone) {
  auto a = participant();
  auto b = participant();
  ASSERT_TRUE(a && b);
  auto reader = Reader<UavState>::create(b);
  ASSERT_TRUE(reader.ok());
  {
    auto writer = Writer<UavState>::create(a);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(writer->waitForReaders(1, 5s));
    ASSERT_FALSE(writer->write(sampleState()));
    ASSERT_EQ(receive(*reader, 1, 5s).messages.size(), 1u);
  }  // writer deleted: its instance is disposed
  std::vector<uint32_t> gone;
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (gone.empty() && std::chrono::steady_clock::now() < deadline) {
    reader->waitForData(50ms);
    gone = reader->take().gone;
  }
  ASSERT_EQ(gone.size(), 1u);
  EXPECT_EQ(gone[0], sampleState().uav_id);
}

// The DepthFrame crosses a process boundary: the child publishes, the parent receives.
TEST(DdsTwoProcess, FullSizeDepthFrameArrivesIntact) {
  const DdsConfig config = testConfig();  // computed before fork: same domain and partition
  constexpr int kFrames = 3;
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // No gtest assertions here: report through the exit code only.
    auto p = Participant::create(config);
    if (!p.ok()) _exit(10);
    auto writer = Writer<DepthFrame>::create(*p);
    if (!writer.ok()) _exit(11);
    if (!writer->waitForReaders(1, 20s)) _exit(12);
    for (int i = 0; i < kFrames; ++i) {
      DepthFrame f = sampleFrame(752, 434, 100 + i);
      f.seq = i + 1;
      if (writer->write(f)) _exit(13);
    }
    if (!writer->waitForAcks(20s)) _exit(14);
    _exit(0);
  }
  auto p = Participant::create(config);
  ASSERT_TRUE(p.ok()) << p.error().message();
  auto reader = Reader<DepthFrame>::create(*p);
  ASSERT_TRUE(reader.ok());
  Batch<DepthFrame> got = receive(*reader, kFrames, 30s);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  ASSERT_TRUE(got.rejected.empty()) << got.rejected[0].message();
  ASSERT_EQ(got.messages.size(), static_cast<size_t>(kFrames));
  SequenceTracker seqs;
  for (int i = 0; i < kFrames; ++i) {
    DepthFrame expected = sampleFrame(752, 434, 100 + i);
    expected.seq = i + 1;
    EXPECT_FALSE(seqs.accept(got.messages[i].uav_id, got.messages[i].seq));
    EXPECT_TRUE(got.messages[i] == expected) << "frame " << i << " differs";
  }
}

// A UAV process that dies without a word is reported gone once its liveliness lease expires.
TEST(DdsTwoProcess, KilledUavIsReportedGoneAfterLease) {
  const DdsConfig config = testConfig();
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(ready[0]);
    auto p = Participant::create(config);
    if (!p.ok()) _exit(10);
    auto writer = Writer<UavState>::create(*p);
    if (!writer.ok() || !writer->waitForReaders(1, 20s)) _exit(11);
    if (writer->write(sampleState())) _exit(12);
    if (!writer->waitForAcks(20s)) _exit(13);
    const char byte = 1;
    if (write(ready[1], &byte, 1) != 1) _exit(14);
    for (;;) pause();  // until SIGKILL
  }
  close(ready[1]);
  auto p = Participant::create(config);
  ASSERT_TRUE(p.ok());
  auto reader = Reader<UavState>::create(*p);
  ASSERT_TRUE(reader.ok());
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1);
  close(ready[0]);
  ASSERT_EQ(receive(*reader, 1, 10s).messages.size(), 1u);
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  const auto killed_at = std::chrono::steady_clock::now();
  std::vector<uint32_t> gone;
  while (gone.empty() && std::chrono::steady_clock::now() < killed_at + 15s) {
    reader->waitForData(100ms);
    gone = reader->take().gone;
  }
  ASSERT_EQ(gone.size(), 1u) << "no liveliness loss within 15 s";
  EXPECT_EQ(gone[0], sampleState().uav_id);
  const auto after = std::chrono::steady_clock::now() - killed_at;
  EXPECT_LT(after, 10s) << "lease is 1 s";
}

}  // namespace
}  // namespace gs::protocol
