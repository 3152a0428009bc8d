// Record / play throughput figures (Google Benchmark, not in ctest): CDR serialisation + MCAP
// write, and MCAP read + CDR decode, per message type and size. Run by hand:
//   build/<b>/tests/record/record_bench
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "mimic/msg/introspect.hpp"
#include "mimic/record/cdr.hpp"
#include "mimic/record/mcap.hpp"

namespace mimic::record {
namespace {

std::string bench_path() { return "/tmp/record_bench_" + std::to_string(getpid()) + ".mcap"; }

template <class T>
T sample(benchmark::State& state) {
  T m;
  msg::fill_nondefault(m, 1, static_cast<size_t>(state.range(0)));
  return m;
}
template <>
msg::CompressedImage sample<msg::CompressedImage>(benchmark::State& state) {
  msg::CompressedImage m;
  msg::fill_nondefault(m, 1, 3);
  m.data().assign(static_cast<size_t>(state.range(0)), 0x5a);  // a JPEG of range(0) bytes
  return m;
}

// mimic_record's per-sample work: serialise to CDR, append a Message record.
template <class T>
void BM_Record(benchmark::State& state) {
  const T m = sample<T>(state);
  McapWriter w;
  w.open(bench_path(), "", "bench");
  const uint16_t c = w.add_channel(
      w.add_schema(msg::TypeName<T>::value, "omgidl", idl_schema_text()), "t", "cdr", {});
  std::vector<uint8_t> cdr;
  uint32_t seq = 0;
  for (auto _ : state) {
    serialize_cdr(m, cdr);
    ++seq;
    w.write_message(c, seq, seq, seq, cdr.data(), cdr.size());
  }
  w.close();
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(cdr.size()));
  state.counters["payload_B"] = static_cast<double>(cdr.size());
  std::remove(bench_path().c_str());
}

// mimic_play's per-message work: read the payload, decode it into the IDL class.
template <class T>
void BM_Play(benchmark::State& state) {
  const T m = sample<T>(state);
  {
    McapWriter w;
    w.open(bench_path(), "", "bench");
    const uint16_t c = w.add_channel(
        w.add_schema(msg::TypeName<T>::value, "omgidl", idl_schema_text()), "t", "cdr", {});
    std::vector<uint8_t> cdr;
    serialize_cdr(m, cdr);
    for (uint32_t i = 0; i < 1000; ++i) w.write_message(c, i + 1, i, i, cdr.data(), cdr.size());
    w.close();
  }
  McapReader r(bench_path());
  std::vector<uint8_t> data;
  T out;
  std::string err;
  size_t i = 0, bytes = 0;
  for (auto _ : state) {
    const auto& ref = r.messages()[i++ % r.messages().size()];
    r.read(ref, data);
    if (!deserialize_cdr(data.data(), data.size(), out, err)) state.SkipWithError(err.c_str());
    bytes += data.size();
  }
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(static_cast<int64_t>(bytes));
  std::remove(bench_path().c_str());
}

BENCHMARK_TEMPLATE(BM_Record, msg::JointState)->Arg(26);
BENCHMARK_TEMPLATE(BM_Record, msg::Skeleton)->Arg(23);
BENCHMARK_TEMPLATE(BM_Record, msg::CompressedImage)->Arg(100'000);
BENCHMARK_TEMPLATE(BM_Play, msg::JointState)->Arg(26);
BENCHMARK_TEMPLATE(BM_Play, msg::Skeleton)->Arg(23);
BENCHMARK_TEMPLATE(BM_Play, msg::CompressedImage)->Arg(100'000);

}  // namespace
}  // namespace mimic::record

BENCHMARK_MAIN();
