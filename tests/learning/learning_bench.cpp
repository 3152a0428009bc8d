// mimic_learning benchmarks (figures only, never asserted):
//   - training 16 joints on 10 minutes of 5 Hz data (3000 samples, 3 inputs per joint) with PSO
//     50 x 50 (issue 4's goal: all 16 in under 1 s on this machine), Levenberg-Marquardt, Adam;
//     joints in parallel on every core (threads = 0), and one joint on one thread;
//   - run-time inference of 26 joint networks per sample (the full NAO), plain and with seed
//     004's 30-sample window.
// Run: build/<b>/tests/learning/learning_bench [--benchmark_filter=Pso]
#include <benchmark/benchmark.h>

#include <chrono>
#include <thread>

#include "mimic/learning/predictor.hpp"
#include "mimic/learning/training.hpp"
#include "synthetic.hpp"

namespace mimic::learning {
namespace {

const Dataset& robot16() {
  static const Dataset d = test::robot_dataset(16, 10, 5, 60);  // 3000 samples
  return d;
}

void train_all(benchmark::State& state, Trainer trainer, unsigned threads, size_t joints) {
  const Dataset& d = robot16();
  TrainConfig cfg;
  cfg.trainers = {trainer};
  cfg.threads = threads;
  for (size_t j = 0; j < joints; ++j) cfg.joints.push_back({d.joint_names[j], {}});
  double err = 0.0, cpu = 0.0;
  uint64_t evals = 0;
  for (auto _ : state) {
    auto models = train(d, cfg);
    if (!models) {
      state.SkipWithError(models.error().message.c_str());
      return;
    }
    err = (*models)[0].mean_train_error_pct();
    cpu = 0.0;
    evals = 0;
    for (const auto& j : (*models)[0].joints) {
      cpu += j.report.seconds;
      evals += j.report.evaluations;
    }
  }
  state.counters["joints"] = static_cast<double>(joints);
  state.counters["samples"] = static_cast<double>(d.sample_count());
  state.counters["train_err_pct"] = err;
  state.counters["sum_joint_s"] = cpu;
  state.counters["evals"] = static_cast<double>(evals);
  state.counters["threads"] = threads ? threads : std::thread::hardware_concurrency();
  state.SetLabel(std::string(kernel_isa()));
}

void BM_Pso50x50_16Joints(benchmark::State& s) { train_all(s, Trainer::pso, 0, 16); }
void BM_Pso50x50_1Joint_1Thread(benchmark::State& s) { train_all(s, Trainer::pso, 1, 1); }
void BM_Lm_16Joints(benchmark::State& s) { train_all(s, Trainer::lm, 0, 16); }
void BM_Lm_1Joint_1Thread(benchmark::State& s) { train_all(s, Trainer::lm, 1, 1); }
void BM_Adam_16Joints(benchmark::State& s) { train_all(s, Trainer::adam, 0, 16); }
BENCHMARK(BM_Pso50x50_16Joints)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_Pso50x50_1Joint_1Thread)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Lm_16Joints)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK(BM_Lm_1Joint_1Thread)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Adam_16Joints)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

// 26 joint networks (3 inputs, 20 hidden) with random weights, as a full NAO model.
Model nao_sized_model(uint32_t window, std::vector<std::string>& features) {
  Model m;
  m.robot = "bench";
  uint64_t s = 99;
  const auto next = [&] {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * 0x1.0p-53 * 2.0 - 1.0;
  };
  features.clear();
  for (int j = 0; j < 26; ++j) {
    JointModel jm;
    jm.joint = "J" + std::to_string(j);
    for (const char* ax : {".x", ".y", ".z"}) {
      features.push_back("f" + std::to_string(j) + ax);
      jm.inputs.push_back(features.back());
    }
    jm.window = window;
    jm.hidden = 20;
    jm.normalisation = {{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}, -1.5, 1.5};
    jm.weights.resize(weight_count(jm.input_size(), 20));
    for (auto& w : jm.weights) w = next();
    m.joints.push_back(std::move(jm));
  }
  return m;
}

void inference(benchmark::State& state, uint32_t window) {
  std::vector<std::string> names;
  const Model m = nao_sized_model(window, names);
  auto pred = ModelPredictor::create(m, names);
  if (!pred) {
    state.SkipWithError(pred.error().message.c_str());
    return;
  }
  std::vector<double> f(names.size()), out(26);
  double t = 0.0;
  for (auto _ : state) {
    t += 0.01;
    for (size_t i = 0; i < f.size(); ++i) f[i] = std::sin(t + static_cast<double>(i));
    benchmark::DoNotOptimize(pred->predict(f, out));
    benchmark::ClobberMemory();
  }
  state.counters["joints"] = 26;
  state.counters["window"] = window;
}
void BM_Inference26Joints(benchmark::State& s) { inference(s, 1); }
void BM_Inference26Joints_Window30(benchmark::State& s) { inference(s, 30); }
BENCHMARK(BM_Inference26Joints)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Inference26Joints_Window30)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mimic::learning

BENCHMARK_MAIN();
