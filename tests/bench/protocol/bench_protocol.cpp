// Cost of moving one 752x434 depth frame through each protocol layer. The peer is a plain
// memcpy of the same 650 kB, so ratios read as "copies' worth" of work.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstring>

#include "../../protocol/sample_messages.h"
#include "gs/protocol/dds.h"
#include "gs/protocol/json.h"
#include "gs/protocol/validation.h"
#include "idl_convert.h"

namespace {

using namespace gs::protocol;
using namespace std::chrono_literals;

const DepthFrame& frame() {
  static const DepthFrame f = testing::sampleFrame(752, 434, 1);
  return f;
}

void BM_MemcpyPeer(benchmark::State& state) {
  const auto& src = frame().image.depth_mm;
  std::vector<uint16_t> dst(src.size());
  for (auto _ : state) {
    std::memcpy(dst.data(), src.data(), src.size() * sizeof(uint16_t));
    benchmark::DoNotOptimize(dst.data());
  }
}
BENCHMARK(BM_MemcpyPeer);

void BM_Validate(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(validate(frame()));
}
BENCHMARK(BM_Validate);

void BM_IdlEncodeDecode(benchmark::State& state) {
  for (auto _ : state) {
    idl::Encoded<DepthFrame> e;
    idl::encode(frame(), e);
    Result<DepthFrame> r = idl::decode(e.sample);
    benchmark::DoNotOptimize(r.ok());
  }
}
BENCHMARK(BM_IdlEncodeDecode);

void BM_JsonRoundTrip(benchmark::State& state) {
  for (auto _ : state) {
    const std::string text = toJson(frame()).dump();
    Result<DepthFrame> r = fromJsonText<DepthFrame>(text);
    benchmark::DoNotOptimize(r.ok());
  }
}
BENCHMARK(BM_JsonRoundTrip);

// Write + take between two participants of this process (Cyclone's local delivery path).
void BM_DdsWriteTake(benchmark::State& state) {
  DdsConfig config;
  config.domain_id = domainIdFromPid();
  config.partition = "gs-bench-" + std::to_string(getpid());
  auto a = Participant::create(config);
  auto b = Participant::create(config);
  if (!a.ok() || !b.ok()) return state.SkipWithError("participant");
  auto reader = Reader<DepthFrame>::create(*b);
  auto writer = Writer<DepthFrame>::create(*a);
  if (!reader.ok() || !writer.ok() || !writer->waitForReaders(1, 5s)) {
    return state.SkipWithError("endpoints");
  }
  DepthFrame f = frame();
  for (auto _ : state) {
    ++f.seq;
    if (writer->write(f)) return state.SkipWithError("write");
    size_t got = 0;
    while (got == 0) {
      reader->waitForData(1s);
      got = reader->take(1).messages.size();
    }
  }
}
BENCHMARK(BM_DdsWriteTake)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
