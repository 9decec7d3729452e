// gs-dds-probe: one DDS participant in a process of its own, for the security tests (Cyclone
// allows one security configuration per domain and process, so the station under test and
// each intruder must be separate processes, as on a real site). It says a hello for --hello-id
// and tries to write the station's topics; prints what it could do as one JSON line.
//   gs-dds-probe --domain D --partition P [--security DIR --identity WHO] --hello-id N
//                [--wait-ms T]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "gs/protocol/dds.h"
#include "sample_messages.h"

using namespace gs::protocol;

int main(int argc, char** argv) {
  DdsConfig c;
  uint32_t hello_id = 0;
  int wait_ms = 5000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--domain") c.domain_id = static_cast<uint32_t>(std::stoul(value));
    if (flag == "--partition") c.partition = value;
    if (flag == "--security") c.security_dir = value;
    if (flag == "--identity") c.security_identity = value;
    if (flag == "--hello-id") hello_id = static_cast<uint32_t>(std::stoul(value));
    if (flag == "--wait-ms") wait_ms = std::stoi(value);
  }
  auto p = Participant::create(c);
  if (!p) {
    std::printf("{\"participant\":false,\"error\":\"%s\"}\n", p.error().message().c_str());
    return 2;
  }
  const auto wait = std::chrono::milliseconds(wait_ms);
  auto hello = Writer<UavHello>::create(*p);
  bool matched = false, written = false;
  if (hello) {
    matched = hello->waitForReaders(1, wait);
    UavHello h = gs::protocol::testing::sampleHello();
    h.uav_id = hello_id;
    written = !hello->write(h);
    hello->waitForAcks(wait);
  }
  auto plan = Writer<PathAssignment>::create(*p);
  auto tick = Writer<ClockTick>::create(*p);
  if (plan) {
    (void)plan->write(gs::protocol::testing::samplePath(3));
    plan->waitForAcks(std::chrono::milliseconds(500));
  }
  std::printf(
      "{\"participant\":true,\"hello_writer\":%s,\"matched\":%s,\"hello_written\":%s,"
      "\"plan_writer\":%s,\"tick_writer\":%s}\n",
      hello ? "true" : "false", matched ? "true" : "false", written ? "true" : "false",
      plan ? "true" : "false", tick ? "true" : "false");
  return 0;
}
