// mvn_gateway_bench (Google Benchmark): the gateway's per-sample cost, stage by stage, on a real
// CMU frame encoded as MVN quaternion datagrams. Prints figures; asserts nothing.
//   BM_ParseDatagram        header + 23-segment payload validation and decode
//   BM_DecodeSample/1|3     Decoder::feed for one sample in 1 or 3 datagrams (reassembly)
//   BM_DecodeConvert        + conversion to mimic::msg::BodyPose
//   BM_DecodeConvertPublish + Writer<BodyPose>::write (fast | cyclone), one matched reader
#include <benchmark/benchmark.h>
#include <unistd.h>

#include "mimic/core/dds.hpp"
#include "mimic/motion/body_model.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/mvn_gateway/body_pose.hpp"
#include "mimic/mvn_gateway/encoder.hpp"

#include "domain.hpp"

namespace {
using namespace mimic;
using namespace mimic::mvn_gateway;

// Frame 600 of CMU 01_01 as MVN items (what mimic_replay sends).
std::vector<SegmentQuat> cmu_items() {
  std::vector<SegmentQuat> items(23);
  auto bvh = motion::Bvh::load("/usr/share/assimp/models/BVH/01_01.bvh");
  if (!bvh) return items;
  auto seg = motion::mvn_segments(*bvh, bvh->pose(600));
  for (size_t s = 0; s < 23 && seg; ++s) {
    items[s].id = static_cast<int32_t>(motion::kMvnSegments[s].id);
    for (int k = 0; k < 3; ++k)
      items[s].position[static_cast<size_t>(k)] = static_cast<float>((*seg)[s].position_m[k]);
    const auto& q = (*seg)[s].orientation;
    items[s].orientation = {static_cast<float>(q.w()), static_cast<float>(q.x()),
                            static_cast<float>(q.y()), static_cast<float>(q.z())};
  }
  return items;
}

const std::vector<SegmentQuat>& items() {
  static const auto v = cmu_items();
  return v;
}

// Datagrams of sample k, split to fit max_bytes.
void encode(uint32_t k, size_t max_bytes, std::vector<std::vector<uint8_t>>& out) {
  SampleHeader h;
  h.sample_counter = k;
  h.time_code_ms = k * 8;
  encode_quaternion_pose(h, items(), max_bytes, out);
}

void BM_ParseDatagram(benchmark::State& state) {
  std::vector<std::vector<uint8_t>> dg;
  encode(1, 1472, dg);
  Datagram out;
  for (auto _ : state) {
    auto r = parse_datagram(dg[0].data(), dg[0].size(), Limits{}, out);
    benchmark::DoNotOptimize(r);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * dg[0].size()));
}
BENCHMARK(BM_ParseDatagram);

// Counter patched in place: no re-encoding inside the timed loop.
void set_counter(std::vector<uint8_t>& d, uint32_t k) { be::put_u32(d.data() + 6, k); }

void BM_DecodeSample(benchmark::State& state) {
  const size_t parts = static_cast<size_t>(state.range(0));
  const size_t max_bytes = parts == 1 ? 1472 : 24 + 32 * ((23 + parts - 1) / parts);
  Decoder dec;
  std::vector<std::vector<uint8_t>> dg;
  encode(0, max_bytes, dg);
  uint32_t k = 0;
  for (auto _ : state) {
    ++k;  // each sample has its own counter: no duplicates
    for (auto& d : dg) {
      set_counter(d, k);
      benchmark::DoNotOptimize(dec.feed(d.data(), d.size(), 1, 1));
    }
  }
  if (dec.counters().samples != k) state.SkipWithError("samples lost");
  state.counters["datagrams/sample"] = static_cast<double>(dg.size());
}
BENCHMARK(BM_DecodeSample)->Arg(1)->Arg(3);

void BM_DecodeConvert(benchmark::State& state) {
  Decoder dec;
  std::vector<std::vector<uint8_t>> dg;
  encode(0, 1472, dg);
  msg::BodyPose out;
  uint32_t k = 0;
  for (auto _ : state) {
    set_counter(dg[0], k++);
    if (dec.feed(dg[0].data(), dg[0].size(), 1, 1).outcome == Decoder::Outcome::pose)
      to_body_pose(dec.pose(), 1.0, out);
    benchmark::DoNotOptimize(out);
  }
  if (dec.counters().samples != k) state.SkipWithError("samples lost");
}
BENCHMARK(BM_DecodeConvert);

void BM_DecodeConvertPublish(benchmark::State& state) {
  dds::DdsConfig cfg;
  cfg.vendor = state.range(0) == 0 ? "fast" : "cyclone";
  cfg.domain_id = test::domain_for();
  cfg.topic_namespace = "mvn_bench_" + std::to_string(getpid());
  auto p = dds::Participant::create(cfg, "mvn_bench");
  if (!p) {
    state.SkipWithError(p.error().message.c_str());
    return;
  }
  auto writer = (*p)->writer<msg::BodyPose>(kBodyPoseTopic, dds::Qos::sensor_stream());
  auto reader = (*p)->reader<msg::BodyPose>(kBodyPoseTopic, dds::Qos::sensor_stream());
  writer->wait_for_readers(1, std::chrono::milliseconds(5000));
  Decoder dec;
  std::vector<std::vector<uint8_t>> dg;
  encode(0, 1472, dg);
  msg::BodyPose out;
  uint32_t k = 0;
  for (auto _ : state) {
    set_counter(dg[0], k++);
    if (dec.feed(dg[0].data(), dg[0].size(), wall_now_ns(), mono_now_ns()).outcome ==
        Decoder::Outcome::pose) {
      to_body_pose(dec.pose(), 1.0, out);
      writer->write(out);
    }
    if ((k & 63) == 0) {
      state.PauseTiming();
      reader->take_all();
      state.ResumeTiming();
    }
  }
  state.SetLabel(cfg.vendor);
}
BENCHMARK(BM_DecodeConvertPublish)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
