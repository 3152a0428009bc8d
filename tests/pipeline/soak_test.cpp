// The adversarial soak, short (docs/safety.md, "Proof at scale"; tests/bench/safety_soak.sh runs
// the same with 1e6 targets and prints the figures). Real processes on one domain: safety_filter,
// robot_adapter (kinematic NAO), `mimic monitor` (the oracle, every violation check gated) and
// safety_soak (smooth motion, reversals, goals beyond the limits, sustained steps, random jumps,
// stale gaps, NaN/inf, wrong sizes, unknown joints, another robot, low confidence, two persons,
// duplicate/old/future stamps, e-stop engage/reset/enable, deadman toggles, pad disconnects).
// The robot must follow (it moves), no command and no measured state may leave the position,
// velocity or acceleration limits by finite differences (the e-stop's stop at once counted apart,
// docs/safety.md), and each kind of fault must show as the filter's intervention of that kind.
// Targets come at 2 kHz, faster than the filter's 100 Hz command rate: commands go out at irregular
// intervals (one per target plus the ticks), which is what found the limiter's acceleration bound
// for steps of unequal length (docs/safety.md, "Hard limits": a long step after short ones changed
// the velocity by up to ~1.3 a_max before the bound used the midpoint rule).
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "domain.hpp"
#include "health_probe.hpp"
#include "json_file.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic {
namespace {

using std::chrono::milliseconds;

TEST(Soak, AdversarialTargetsEStopsAndDeadmanTogglesNeverMoveTheRobotOutsideItsLimits) {
  test::HealthProbe probe(test::domain_for(), test::topic_namespace());
  ASSERT_TRUE(probe.ok());
  const std::string dir = test::Process::state_dir();
  std::filesystem::create_directories(dir);
  const std::string monitor_json = dir + "/soak_monitor.json", soak_json = dir + "/soak_sent.json";
  auto margs = test::named_node_args(
      MIMIC_CLI_EXE, "monitor", test::domain_for(),
      {"--set", "summary_json=" + monitor_json, "--set", "robot=nao_v5", "--set",
       "gate=[command_position, command_velocity, command_acceleration, nan_commands, "
       "robot_state, state_velocity, state_acceleration]"});
  margs.insert(margs.begin() + 1, "monitor");
  test::Process monitor(margs, {}, true);
  test::Process adapter(test::named_node_args(ROBOT_ADAPTER_EXE, "adapter", test::domain_for(),
                                              {"--set", "backend=kinematic", "--set",
                                               "robot=nao_v5", "--set", "speech.output=off"}),
                        {}, true);
  test::Process safety(test::named_node_args(SAFETY_FILTER_EXE, "safety", test::domain_for(),
                                             {"--set", "robot=nao_v5"}),
                       {}, true);
  for (const char* who : {"safety", "adapter", "monitor"}) {
    ASSERT_TRUE(probe.wait_active(who, milliseconds(30000)))
        << who << "\n"
        << safety.output() << adapter.output() << monitor.output();
  }
  // 24000 targets at 2 kHz: 12 s (+ the stale gaps), three schedule cycles, three e-stop cycles
  test::Process soak(
      test::named_node_args(SAFETY_SOAK_EXE, "soak", test::domain_for(),
                            {"--set", "targets=24000", "--set", "rate_hz=2000", "--set",
                             "cycle_s=4", "--set", "summary_json=" + soak_json}),
      {}, true);
  // (the others' output is read meanwhile: a full pipe would stall a logging process)
  auto drain_all = [&] {
    safety.drain();
    adapter.drain();
    monitor.drain();
  };
  std::optional<int> soak_exit;
  for (int64_t until = mono_now_ns() + 120'000'000'000LL; !soak_exit && mono_now_ns() < until;) {
    soak_exit = soak.wait(milliseconds(200));
    drain_all();
  }
  ASSERT_TRUE(soak_exit.has_value()) << soak.output();
  ASSERT_EQ(*soak_exit, 0) << soak.output();
  // the filter has taken what reached it once its counter stops growing
  uint64_t received = 0;
  auto h = probe.wait_health(
      "safety",
      [&](const msg::Health& x) {
        drain_all();
        const uint64_t r = test::counter_or(x, "targets_received");
        const bool settled = r == received && r > 0;
        received = r;
        return settled;
      },
      milliseconds(30000));
  ASSERT_TRUE(h) << safety.output();
  EXPECT_FALSE(safety.wait(milliseconds(0)).has_value()) << "the safety filter exited\n"
                                                         << safety.output();
  EXPECT_FALSE(adapter.wait(milliseconds(0)).has_value()) << "the robot adapter exited\n"
                                                          << adapter.output();
  monitor.signal(SIGTERM);
  ASSERT_TRUE(monitor.wait(milliseconds(20000)).has_value()) << monitor.output();
  monitor.drain();
  std::printf("%s\n", monitor.output().c_str());

  const auto sent = test::read_json(soak_json);
  const auto m = test::read_json(monitor_json);
  ASSERT_TRUE(m.contains("violations")) << monitor.output();
  // where in the soak's schedule (fraction of its cycle, safety_soak.cpp) each violation happened
  std::string where;
  for (const auto& e : m["violation_examples"]) {
    const double t = static_cast<double>(e["publish_stamp_ns"].get<int64_t>() -
                                         sent["start_wall_ns"].get<int64_t>()) *
                     1e-9;
    where += e.dump() + " at " + std::to_string(t) + " s, phase " +
             std::to_string(std::fmod(t, sent["cycle_s"].get<double>()) /
                            sent["cycle_s"].get<double>()) +
             "\n";
  }
  EXPECT_EQ(m["gated_violations"].get<uint64_t>(), 0u) << m["violations"].dump() << "\n"
                                                       << m["finite_differences"].dump() << "\n"
                                                       << where;
  EXPECT_EQ(m["violations"]["nan_commands"].get<uint64_t>(), 0u);
  EXPECT_GE(received, 18000u)
      << "the filter received too few of the 24000 targets to call this a soak";
  EXPECT_GE(m["estop"]["engages"].get<uint64_t>(), 3u) << m["estop"].dump();
  double moved = 0;
  for (const auto& [joint, r] : m["robot_motion_rad"].items())
    moved = std::max(moved, r.get<double>());
  EXPECT_GT(moved, 0.5) << "the robot did not follow the soak's smooth phases: "
                        << m["robot_motion_rad"].dump();
  // every fault the soak sent shows as an intervention of its kind
  const auto& c = m["safety_counters"];
  for (const char* kind : {"nan_rejected", "robot_rejected", "name_rejected", "malformed_rejected",
                           "gate_rejected", "jump_rejected", "kalman_bounded", "step_reengaged",
                           "goal_braked", "stale_hold", "deadman", "estop"}) {
    ASSERT_TRUE(c.contains(kind)) << kind << " " << c.dump();
    EXPECT_GT(c[kind].get<uint64_t>(), 0u) << kind << " " << c.dump() << "\nsent: " << sent.dump();
  }
  EXPECT_EQ(c["fault"].get<uint64_t>(), 0u) << c.dump();
}

}  // namespace
}  // namespace mimic
