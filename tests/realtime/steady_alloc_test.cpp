// The control steps allocate nothing once warm (docs/latency.md, "Real-time settings"): the
// safety filter's cycle (joint state, target, command: what its node does per target) and the
// retargeter's step (decode, mappings, headset, gamepad, derived joints) on recorded motion, with
// every operator new of this process counted while a step runs. A step that allocates can block in
// malloc's locks and page faults, which is what a locked, SCHED_FIFO process must never do.
// The DDS take and write around a step are the vendors' (Cyclone allocates a serdata per sample);
// they are not counted here.
#include <gtest/gtest.h>

#include <execinfo.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "../retargeter/recorded_pose.hpp"
#include "mimic/motion/body_model.hpp"
#include "mimic/retargeter/retargeter.hpp"
#include "mimic/safety_filter/filter.hpp"

namespace {
thread_local bool t_counting = false;
std::atomic<uint64_t> g_allocations{0};
// the call stack of the first allocation counted (printed when a test fails)
void* g_first[32];
int g_first_depth = 0;
void count_allocation() {
  if (g_allocations.fetch_add(1, std::memory_order_relaxed) == 0 && g_first_depth == 0) {
    t_counting = false;  // backtrace() itself may allocate
    g_first_depth = backtrace(g_first, 32);
    t_counting = true;
  }
}
}  // namespace

// Every allocation of this test binary goes through these (malloc/free underneath; GCC cannot see
// that the replaced operator new is malloc).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (t_counting) count_allocation();
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (t_counting) count_allocation();
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace mimic {
namespace {

// Counts the allocations of fn() on this thread; prints where the first one came from.
template <class Fn>
uint64_t allocations_of(Fn&& fn) {
  g_allocations.store(0);
  g_first_depth = 0;
  void* warm[1];
  backtrace(warm, 1);  // loads what backtrace() needs before counting starts
  t_counting = true;
  fn();
  t_counting = false;
  const uint64_t n = g_allocations.load();
  if (n > 0) {
    std::fprintf(stderr, "first of %llu allocations:\n", static_cast<unsigned long long>(n));
    backtrace_symbols_fd(g_first, g_first_depth, 2);
  }
  return n;
}

TEST(SteadyStateAllocationTest, TheSafetyFilterCycleAllocatesNothingOnceWarm) {
  using namespace safety_filter;
  const auto profile = robot_model::RobotProfile::load_by_id("nao_v5").value();
  SafetyFilterConfig cfg;  // the shipped chain: gate, jumps, moving average, Kalman, limits
  cfg.watchdog.startup_hold_s = 0;
  auto sut = std::move(SafetyFilter::create(profile, cfg).value());
  const auto names = profile.joint_names();
  std::vector<double> state = profile.posture("").value(), zero(names.size(), 0.0), none;
  int64_t now = 1'000'000'000;
  sut->on_joint_state({"nao_v5", names, state, zero}, now);
  sut->on_estop(EStopEvent{false, false, true, "test", "", 1}, now);
  sut->command(now);
  auto target = [&](int k) {
    std::vector<double> q(names.size());
    for (size_t i = 0; i < q.size(); ++i) {
      const auto& j = profile.joints()[i];
      q[i] = 0.5 * (j.lower_rad + j.upper_rad) +
             0.2 * j.range() * std::sin(2 * M_PI * k / 240.0 + static_cast<double>(i));
    }
    return q;
  };
  std::vector<std::vector<double>> frames;
  for (int k = 0; k < 1200; ++k) frames.push_back(target(k));
  auto cycle = [&](int k) {
    now += 8'333'333;  // 120 Hz
    sut->on_joint_state({"nao_v5", names, state, zero}, now);
    sut->on_target({"nao_v5", names, frames[static_cast<size_t>(k)], none, 1.0, 1, now}, now);
    const Command* c = sut->command(now);
    state = c->positions;  // a robot that follows exactly (assigns into existing capacity)
  };
  for (int k = 0; k < 600; ++k) cycle(k);  // ramp done, filters primed
  ASSERT_EQ(sut->mode(), Mode::following) << "the measured path must be the following one";
  const uint64_t n = allocations_of([&] {
    for (int k = 600; k < 1200; ++k) cycle(k);
  });
  EXPECT_EQ(n, 0u) << "allocations in 600 steady-state cycles";
  EXPECT_EQ(sut->mode(), Mode::following);
}

TEST(SteadyStateAllocationTest, TheRetargeterStepAllocatesNothingOnceWarm) {
  using namespace retargeter;
  const auto nao = robot_model::RobotProfile::load_by_id("nao_v5").value();
  Retargeter rt(nao, *load_mapping(default_mapping_path(nao), nao));
  auto bvh = motion::Bvh::load(test::kCmuBvh);
  ASSERT_TRUE(bvh);
  std::vector<msg::BodyPose> poses;
  for (size_t f = 0; f < bvh->frame_count(); f += 2) poses.push_back(test::body_pose_of(*bvh, f));
  ASSERT_GT(poses.size(), 1000u);
  BodyInput in;
  Targets t;
  t.reset(nao.joints().size());
  GamepadInput pad;
  const Eigen::Quaterniond head(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()));
  auto step = [&](size_t i) {
    decode(poses[i % poses.size()], in);
    t.clear();
    rt.map_body(in, t);
    rt.map_headset(head, t);
    rt.map_gamepad(pad, 0.008, t);
    rt.map_derived(t);
  };
  for (size_t i = 0; i < 300; ++i) step(i);
  const uint64_t n = allocations_of([&] {
    for (size_t i = 300; i < poses.size(); ++i) step(i);
  });
  EXPECT_EQ(n, 0u) << "allocations in " << poses.size() - 300 << " steady-state steps";
  EXPECT_GT(t.count(), 20u) << "the steps mapped the body";
}

}  // namespace
}  // namespace mimic
