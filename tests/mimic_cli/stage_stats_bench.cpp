// Cost of `mimic monitor`'s bounded storage per sample: LogHistogram::add (one per stage sample),
// its percentile (three per stage at the end), DecimatedTrace::add (one per plotted joint sample).
// Prints figures, asserts nothing: build/<b>/tests/mimic_cli/stage_stats_bench
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "decimated_trace.hpp"
#include "stage_stats.hpp"

namespace {

std::vector<double> latencies_us() {
  std::mt19937_64 rng(1);
  std::exponential_distribution<double> tail(1.0 / 300.0);
  std::vector<double> v(1 << 16);
  for (auto& x : v) x = 800.0 + tail(rng);
  return v;
}

void BM_LogHistogramAdd(benchmark::State& state) {
  const auto v = latencies_us();
  mimic::cli::LogHistogram h;
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(h.add(v[i++ & (v.size() - 1)]));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LogHistogramAdd);

void BM_LogHistogramP99(benchmark::State& state) {
  const auto v = latencies_us();
  mimic::cli::LogHistogram h;
  for (int k = 0; k < 100; ++k)
    for (double x : v) h.add(x);
  for (auto _ : state) benchmark::DoNotOptimize(h.percentile(99));
}
BENCHMARK(BM_LogHistogramP99);

// what the monitor did before, for comparison: a growing vector (amortised push_back)
void BM_VectorPushBack(benchmark::State& state) {
  const auto v = latencies_us();
  std::vector<double> all;
  size_t i = 0;
  for (auto _ : state) {
    all.push_back(v[i++ & (v.size() - 1)]);
    if (all.size() == (1u << 24)) all.clear();
  }
}
BENCHMARK(BM_VectorPushBack);

void BM_DecimatedTraceAdd(benchmark::State& state) {
  const auto v = latencies_us();
  mimic::cli::DecimatedTrace d(4096);
  double t = 0;
  size_t i = 0;
  for (auto _ : state) {
    d.add(t, v[i++ & (v.size() - 1)]);
    t += 0.002;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DecimatedTraceAdd);

}  // namespace

BENCHMARK_MAIN();
