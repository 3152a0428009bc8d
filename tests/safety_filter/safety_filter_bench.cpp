// Safety filter step for the 26 joints of the NAO (goal: under 10 us): one joint target through the
// whole chain (checks, gate, joint and Cartesian jump rejection with KDL forward kinematics of both
// arms, moving average, constrained Kalman filter) and the joint command it produces (mode, hard
// limits), plus the robot's joint state of that cycle. Variants show what each stage costs.
//   safety_filter_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "mimic/safety_filter/filter.hpp"
#include "mimic/safety_filter/kalman.hpp"
#include "mimic/safety_filter/limiter.hpp"

namespace mimic::safety_filter {
namespace {

struct Rig {
  robot_model::RobotProfile profile;
  std::unique_ptr<SafetyFilter> sut;
  std::vector<std::string> names;
  std::vector<std::vector<double>> frames;  // a smooth periodic motion of every joint, 1000 targets
  std::vector<double> state, zero, none;
  int64_t now = 1'000'000'000;

  explicit Rig(SafetyFilterConfig cfg)
      : profile(robot_model::RobotProfile::load_by_id("nao_v5").value()) {
    cfg.watchdog.startup_hold_s = 0;
    cfg.ramp.enabled = false;
    sut = std::move(SafetyFilter::create(profile, cfg).value());
    names = profile.joint_names();
    const auto neutral = profile.posture("").value();
    for (int k = 0; k < 1000; ++k) {
      std::vector<double> q(names.size());
      for (size_t i = 0; i < q.size(); ++i) {
        const auto& j = profile.joints()[i];
        const double mid = 0.5 * (j.lower_rad + j.upper_rad);
        q[i] = mid + 0.2 * j.range() * std::sin(2 * M_PI * 6 * k / 1000.0 + static_cast<double>(i));
      }
      frames.push_back(q);
    }
    state = neutral;
    zero.assign(names.size(), 0.0);
    sut->on_joint_state({"nao_v5", names, state, zero}, now);
    // the operator's enable: the filter starts disabled (docs/safety.md, "E-stop")
    sut->on_estop(EStopEvent{false, false, true, "bench", "", 1}, now);
    sut->command(now);
  }
  // One 120 Hz cycle: the robot's state, a target, its command (what the node does per target).
  const Command* cycle(size_t k) {
    now += 8'333'333;
    sut->on_joint_state({"nao_v5", names, state, zero}, now);
    sut->on_target({"nao_v5", names, frames[k % frames.size()], none, 1.0, 1, now}, now);
    const Command* c = sut->command(now);
    state = c->positions;
    return c;
  }
};

void run(benchmark::State& st, const SafetyFilterConfig& cfg) {
  Rig rig(cfg);
  size_t k = 0;
  for (int w = 0; w < 200; ++w) rig.cycle(k++);  // warm-up: filters primed, caches filled
  for (auto _ : st) benchmark::DoNotOptimize(rig.cycle(k++));
  st.counters["joints"] = static_cast<double>(rig.names.size());
  st.counters["interventions"] = static_cast<double>(rig.sut->interventions());
  if (getenv("BENCH_KINDS")) {
    for (size_t i = 0; i < kKindCount; ++i) {
      if (rig.sut->counters()[i])
        std::fprintf(stderr, "  %s=%llu\n", kind_name(static_cast<Kind>(i)),
                     static_cast<unsigned long long>(rig.sut->counters()[i]));
    }
  }
  if (rig.sut->mode() != Mode::following)
    st.SkipWithError("not following: the benchmark measured the wrong path");
}

void BM_FilterStep26_FullChain(benchmark::State& st) { run(st, SafetyFilterConfig{}); }
BENCHMARK(BM_FilterStep26_FullChain);

void BM_FilterStep26_NoCartesianJump(benchmark::State& st) {
  SafetyFilterConfig c;
  c.jump.cartesian_enabled = false;
  run(st, c);
}
BENCHMARK(BM_FilterStep26_NoCartesianJump);

void BM_FilterStep26_NoKalman(benchmark::State& st) {
  SafetyFilterConfig c;
  c.kalman.enabled = false;
  run(st, c);
}
BENCHMARK(BM_FilterStep26_NoKalman);

void BM_FilterStep26_LimitsOnly(benchmark::State& st) {
  SafetyFilterConfig c;
  c.kalman.enabled = false;
  c.moving_average.enabled = false;
  c.jump.joint_enabled = false;
  c.jump.cartesian_enabled = false;
  c.gate.enabled = false;
  run(st, c);
}
BENCHMARK(BM_FilterStep26_LimitsOnly);

// A tick between targets: command only (Kalman prediction + hard limits).
void BM_Tick26(benchmark::State& st) {
  Rig rig(SafetyFilterConfig{});
  size_t k = 0;
  for (int w = 0; w < 200; ++w) rig.cycle(k++);
  int64_t t = rig.now;
  for (auto _ : st) {
    t += 10;  // 10 ns apart: stays within the prediction horizon, never stale
    benchmark::DoNotOptimize(rig.sut->command(t));
  }
}
BENCHMARK(BM_Tick26);

void BM_KalmanStepOneJoint(benchmark::State& st) {
  KalmanParams p;
  KalmanBounds b;
  b.lo = Eigen::Vector3d(-2, -8, -40);
  b.hi = Eigen::Vector3d(2, 8, 40);
  MinJerkKalman kf(p, b);
  kf.reset(0);
  int k = 0;
  for (auto _ : st) {
    kf.step(std::sin(0.03 * ++k), 1.0 / 120);
    benchmark::DoNotOptimize(kf.state());
  }
}
BENCHMARK(BM_KalmanStepOneJoint);

void BM_LimiterOneJoint(benchmark::State& st) {
  const JointLimits l{-2.0857, 2.0857, 8.26797, 40.0};
  LimiterState s{0, 0};
  int k = 0;
  for (auto _ : st) {
    LimiterInput in;
    in.p_des = std::sin(0.01 * ++k);
    in.q_meas = s.q;
    benchmark::DoNotOptimize(limit_step(l, in, s));
  }
}
BENCHMARK(BM_LimiterOneJoint);

}  // namespace
}  // namespace mimic::safety_filter

BENCHMARK_MAIN();
