#include "gs/server/dds_bridge.h"

#include <spdlog/spdlog.h>

namespace gs::server {

using protocol::Reader;
using protocol::Writer;

struct DdsBridge::Endpoints {
  std::shared_ptr<protocol::Participant> participant;
  Reader<protocol::UavHello> hellos;
  Reader<protocol::DepthFrame> frames;
  Reader<protocol::UavState> states;
  Reader<protocol::StepDone> steps;
  Writer<protocol::PathAssignment> plans;
  Writer<protocol::ClockTick> ticks;
  Writer<protocol::MissionState> mission;
  protocol::WaitSet inputs;  // every reader above: a step ack wakes the loop at once
};

protocol::Result<std::unique_ptr<DdsBridge>> DdsBridge::create(const protocol::DdsConfig& config,
                                                               Mission* mission) {
  auto participant = protocol::Participant::create(config);
  if (!participant.ok()) return participant.error();
  auto p = *participant;
  auto hellos = Reader<protocol::UavHello>::create(p);
  if (!hellos.ok()) return hellos.error();
  auto frames = Reader<protocol::DepthFrame>::create(p);
  if (!frames.ok()) return frames.error();
  // Frames for ids nobody holds, from another participant, or of another camera are refused
  // by their header, before their image is copied.
  frames->setFramePrecheck(
      [mission](const protocol::FrameHeader& h) { return mission->precheckFrame(h); });
  auto states = Reader<protocol::UavState>::create(p);
  if (!states.ok()) return states.error();
  auto steps = Reader<protocol::StepDone>::create(p);
  if (!steps.ok()) return steps.error();
  auto plans = Writer<protocol::PathAssignment>::create(p);
  if (!plans.ok()) return plans.error();
  auto ticks = Writer<protocol::ClockTick>::create(p);
  if (!ticks.ok()) return ticks.error();
  auto ms = Writer<protocol::MissionState>::create(p);
  if (!ms.ok()) return ms.error();
  auto inputs = protocol::WaitSet::create(p);
  if (!inputs.ok()) return inputs.error();
  for (const protocol::Status& e : {inputs->attach(*hellos), inputs->attach(*frames),
                                    inputs->attach(*states), inputs->attach(*steps)}) {
    if (e) return *e;
  }
  auto ep = std::unique_ptr<Endpoints>(
      new Endpoints{p, std::move(hellos).value(), std::move(frames).value(),
                    std::move(states).value(), std::move(steps).value(), std::move(plans).value(),
                    std::move(ticks).value(), std::move(ms).value(), std::move(inputs).value()});
  return std::unique_ptr<DdsBridge>(new DdsBridge(mission, std::move(ep)));
}

DdsBridge::DdsBridge(Mission* mission, std::unique_ptr<Endpoints> endpoints)
    : mission_(mission), ep_(std::move(endpoints)) {}

DdsBridge::~DdsBridge() { stop(); }

std::shared_ptr<protocol::Participant> DdsBridge::participant() const { return ep_->participant; }

void DdsBridge::start() {
  running_ = true;
  thread_ = std::thread([this] { readLoop(); });
}

void DdsBridge::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void DdsBridge::readLoop() {
  while (running_) {
    bool any = false;
    auto hellos = ep_->hellos.take();
    for (auto& e : hellos.rejected) mission_->onRejected("UavHello", e);
    for (size_t i = 0; i < hellos.messages.size(); ++i) {
      mission_->onHello(hellos.messages[i], hellos.senders[i]);
    }
    any = any || !hellos.empty();

    auto frames = ep_->frames.take(16);
    for (auto& e : frames.rejected) mission_->onRejected("DepthFrame", e);
    for (size_t i = 0; i < frames.messages.size(); ++i) {
      mission_->onFrame(std::move(frames.messages[i]), frames.senders[i]);
    }
    any = any || !frames.empty();

    auto states = ep_->states.take();
    for (auto& e : states.rejected) mission_->onRejected("UavState", e);
    for (size_t i = 0; i < states.messages.size(); ++i) {
      mission_->onState(states.messages[i], states.senders[i]);
    }
    for (uint32_t id : states.gone) mission_->onUavGone(id);
    any = any || !states.empty();

    auto steps = ep_->steps.take();
    for (auto& e : steps.rejected) mission_->onRejected("StepDone", e);
    for (size_t i = 0; i < steps.messages.size(); ++i) {
      mission_->onStepDone(steps.messages[i], steps.senders[i]);
    }
    any = any || !steps.empty();

    // Woken by whichever input comes first (it used to wait on the frames alone, so a step
    // ack waited out the 2 ms: most of a lockstep tick's wall time).
    if (!any) ep_->inputs.wait(std::chrono::milliseconds(20));
  }
}

protocol::Status DdsBridge::sendPlan(const protocol::PathAssignment& plan) {
  return ep_->plans.write(plan);
}
protocol::Status DdsBridge::sendTick(const protocol::ClockTick& tick) {
  return ep_->ticks.write(tick);
}
protocol::Status DdsBridge::sendMissionState(const protocol::MissionState& state) {
  return ep_->mission.write(state);
}

}  // namespace gs::server
