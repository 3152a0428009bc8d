// Retargeter figures: one step for the full NAO (decode + mappings + derived joints; goal < 20 us)
// and one KDL IK solve per hand target. Run: build/release/tests/retargeter/retargeter_bench
#include <benchmark/benchmark.h>

#include <random>

#include "mimic/motion/body_model.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/retargeter/retargeter.hpp"
#include "recorded_pose.hpp"

namespace mimic::retargeter {
namespace {

const robot_model::RobotProfile& profile(const std::string& id) {
  static std::map<std::string, robot_model::RobotProfile> cache;
  auto it = cache.find(id);
  if (it == cache.end()) it = cache.emplace(id, *robot_model::RobotProfile::load_by_id(id)).first;
  return it->second;
}

std::vector<msg::BodyPose> recorded_poses() {
  auto bvh = motion::Bvh::load(test::kCmuBvh);
  std::vector<msg::BodyPose> out;
  for (size_t f = 0; f < bvh->frame_count(); f += 4) out.push_back(test::body_pose_of(*bvh, f));
  return out;
}

void BM_NaoStep(benchmark::State& state) {
  const auto& nao = profile("nao_v5");
  Retargeter rt(nao, *load_mapping(default_mapping_path(nao), nao));
  const auto poses = recorded_poses();
  BodyInput in;
  Targets t;
  t.reset(nao.joints().size());
  GamepadInput pad;
  size_t i = 0;
  for (auto _ : state) {
    decode(poses[i++ % poses.size()], in);
    t.clear();
    rt.map_body(in, t);
    rt.map_headset(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ())), t);
    rt.map_gamepad(pad, 0.008, t);
    rt.map_derived(t);
    benchmark::DoNotOptimize(t.q.data());
  }
  state.counters["joints"] = static_cast<double>(t.count());
}
BENCHMARK(BM_NaoStep)->Unit(benchmark::kMicrosecond);

void ik_bench(benchmark::State& state, const char* robot, bool orientation) {
  const auto& p = profile(robot);
  ChainIk ik(p, "left_arm");
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.2, 0.8), d(-0.05, 0.05);
  // a tracked hand: each target near the previous solution (what the retargeter solves per sample)
  std::vector<double> q(ik.size());
  for (size_t k = 0; k < q.size(); ++k) {
    const auto& j = p.joints()[ik.joints()[k]];
    q[k] = j.lower_rad + u(rng) * j.range();
  }
  size_t converged = 0, n = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto next = q;
    for (size_t k = 0; k < next.size(); ++k)
      next[k] = p.joints()[ik.joints()[k]].clamp(next[k] + d(rng));
    const Eigen::Isometry3d goal = ik.forward(next);
    state.ResumeTiming();
    const IkResult r = ik.solve(goal, q, orientation);
    benchmark::DoNotOptimize(r.q.data());
    converged += r.position_error_m < 1e-3 ? 1 : 0;
    ++n;
    q = r.q;
  }
  state.counters["reached_1mm"] =
      static_cast<double>(converged) / static_cast<double>(std::max<size_t>(n, 1));
}
void BM_IkBimanualPose(benchmark::State& s) { ik_bench(s, "bimanual", true); }
void BM_IkNaoPosition(benchmark::State& s) { ik_bench(s, "nao_v5", false); }
BENCHMARK(BM_IkBimanualPose)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkNaoPosition)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mimic::retargeter

BENCHMARK_MAIN();
