// The safety filter's target stages through SafetyFilter, in simulated time (sim.hpp): target
// checks and the tracking gate, joint-space and Cartesian jumps. Every command is also checked
// against the limits.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mimic/msg/all.hpp"
#include "mimic/msg/buttons.hpp"
#include "mimic/safety_filter/deadman.hpp"
#include "mimic/safety_filter/filter.hpp"
#include "mimic/safety_filter/limiter.hpp"
#include "mimic/safety_filter/moving_average.hpp"
#include "sim.hpp"

namespace mimic::safety_filter {
namespace {

using test::estop_msg;
using test::kMs;
using test::Sim;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

using test::with;

TEST(SafetyFilterTest, RefusesTargetsForAnotherRobotUnknownJointsBadSizesAndNonFiniteValues) {
  Sim sim;
  sim.start();
  const auto before = sim.latest;
  static const std::vector<double> none;
  const auto& n = sim.names;
  std::vector<double> q = sim.robot.q;
  EXPECT_EQ(sim.sut->on_target({"head_2dof", n, q, none, 1.0, 1, 1}, sim.now),
            Verdict::wrong_robot);
  EXPECT_EQ(sim.target({"HeadYaw", "Tail"}, {0.1, 0.2}), Verdict::unknown_joint);
  EXPECT_NE(sim.sut->last_rejection().find("Tail"), std::string::npos);
  EXPECT_EQ(sim.target({"HeadYaw", "HeadYaw"}, {0.1, 0.2}), Verdict::malformed);
  EXPECT_EQ(sim.target({"HeadYaw"}, {0.1, 0.2}), Verdict::malformed);
  EXPECT_EQ(sim.target({}, {}), Verdict::malformed);
  EXPECT_EQ(sim.target({"HeadYaw"}, {kNaN}), Verdict::non_finite);
  EXPECT_EQ(sim.target({"HeadYaw"}, {kInf}), Verdict::non_finite);
  EXPECT_EQ(sim.target({"HeadYaw"}, {-kInf}), Verdict::non_finite);
  EXPECT_EQ(sim.target({"HeadYaw"}, {1e300}), Verdict::non_finite) << "absurd";
  EXPECT_EQ(sim.target({"HeadYaw"}, {0.1}, kNaN), Verdict::non_finite);
  const std::vector<double> bad_v{kNaN};
  EXPECT_EQ(sim.sut->on_target({"nao_v5", {"HeadYaw"}, {0.1}, bad_v, 1.0, 1, 1}, sim.now),
            Verdict::non_finite);
  sim.command();
  EXPECT_EQ(sim.latest, before) << "nothing moved";
  EXPECT_EQ(sim.sut->counter(Kind::robot_rejected), 1u);
  EXPECT_EQ(sim.sut->counter(Kind::name_rejected), 1u);
  EXPECT_EQ(sim.sut->counter(Kind::malformed_rejected), 3u);
  EXPECT_EQ(sim.sut->counter(Kind::nan_rejected), 6u);
  EXPECT_EQ(sim.sut->mode(), Mode::waiting_target) << "no rejected target counts as the first";
}

TEST(SafetyFilterTest, UntrustworthyTrackingStopsTheRobotUntilGoodTrackingReturns) {
  Sim sim;
  sim.start();
  const size_t hy = sim.index("HeadYaw");
  double yaw = 0;
  auto follow = [&](int n, double conf, uint32_t persons) {
    for (int k = 0; k < n; ++k) {
      yaw += 0.02;
      sim.target_and_command(with(sim.robot.q, hy, yaw), conf, persons);
      sim.advance(33 * kMs);
    }
  };
  follow(60, 1.0, 1);
  EXPECT_EQ(sim.sut->mode(), Mode::following);
  follow(30, 1.0, 2);  // a second person walks in (seed 002)
  EXPECT_EQ(sim.sut->mode(), Mode::holding);
  EXPECT_EQ(sim.sut->code(), kHolding);
  EXPECT_NE(sim.sut->reason(sim.now).find("2 persons"), std::string::npos)
      << sim.sut->reason(sim.now);
  const double held = sim.latest[hy];
  follow(30, 0.2, 1);  // low confidence
  EXPECT_NE(sim.sut->reason(sim.now).find("confidence"), std::string::npos);
  EXPECT_NEAR(sim.latest[hy], held, 0.02) << "stopped (within the braking distance)";
  EXPECT_EQ(sim.sut->counter(Kind::gate_rejected), 60u);
  EXPECT_EQ(sim.sut->walk(sim.now)->forward_mps, 0.0);
  follow(60, 1.0, 1);
  EXPECT_EQ(sim.sut->mode(), Mode::following);
  EXPECT_GT(sim.latest[hy], held + 0.5) << "following again (after a ramp, never a jump)";
}

TEST(SafetyFilterTest, ASpikeIsRejectedAndFollowingContinues) {
  Sim sim;
  sim.start();
  const size_t hy = sim.index("HeadYaw");
  auto q = sim.robot.q;
  sim.stream(q, 60);
  EXPECT_EQ(sim.target_and_command(with(q, hy, 1.5)), Verdict::joint_jump);
  EXPECT_EQ(sim.sut->mode(), Mode::following) << "one frame is a spike: following continues";
  EXPECT_EQ(sim.target_and_command(q), Verdict::accepted)
      << "the reference is the last accepted target";
  EXPECT_EQ(sim.sut->counter(Kind::jump_rejected), 1u);
  EXPECT_EQ(sim.sut->code(), kRejected);
  EXPECT_LT(std::fabs(sim.latest[hy]), 1e-6) << "the spike never reached the command";
  sim.advance(600 * kMs);
  sim.target_and_command(q);
  EXPECT_NE(sim.sut->code(), kRejected) << "REJECTED is reported for 0.5 s";
}

// A step that persists is not accepted after one frame: the filter holds, and once the new level
// has lasted settle_frames more targets it re-engages through the activation ramp, the command's
// velocity and acceleration continuous throughout (Sim checks every command).
TEST(SafetyFilterTest, ASustainedStepIsHeldThenReengagedThroughTheRamp) {
  Sim sim;
  sim.start();
  const size_t hy = sim.index("HeadYaw");
  auto q = sim.robot.q;
  sim.stream(q, 60);
  const auto step = with(q, hy, 1.2);
  EXPECT_EQ(sim.target_and_command(step), Verdict::joint_jump);
  sim.advance(33 * kMs);
  EXPECT_EQ(sim.target_and_command(step), Verdict::joint_jump) << "not accepted after one frame";
  EXPECT_EQ(sim.sut->mode(), Mode::holding);
  EXPECT_NE(sim.sut->reason(sim.now).find("holding until the new level has lasted"),
            std::string::npos)
      << sim.sut->reason(sim.now);
  const int settle = SafetyFilterConfig{}.jump.settle_frames;
  for (int k = 3; k <= settle; ++k) {  // the step's k-th target
    sim.advance(33 * kMs);
    EXPECT_EQ(sim.target_and_command(step), Verdict::joint_jump) << k;
    EXPECT_LT(std::fabs(sim.latest[hy]), 1e-9) << "held while the step is not settled";
  }
  sim.advance(33 * kMs);
  EXPECT_EQ(sim.target_and_command(step), Verdict::accepted)
      << "the new level lasted settle_frames more: accepted";
  EXPECT_EQ(sim.sut->counter(Kind::step_reengaged), 1u);
  EXPECT_TRUE(sim.sut->ramping(sim.now)) << "through the activation ramp";
  for (int k = 0; k < 60; ++k) {
    sim.advance(33 * kMs);
    sim.target_and_command(step);
  }
  EXPECT_NEAR(sim.latest[hy], 1.2, 1e-3);
  EXPECT_LE(sim.worst_accel, 1.0 + 1e-6) << "no jump of the command at any transition";
  // a step that flickers (never the same level twice) is never accepted
  for (int k = 0; k < 20; ++k) {
    sim.advance(33 * kMs);
    EXPECT_EQ(sim.target_and_command(with(q, hy, k % 2 == 0 ? -0.5 : 1.2)),
              k % 2 == 0 ? Verdict::joint_jump : Verdict::accepted)
        << k;
  }
}

TEST(SafetyFilterTest, AWristJumpOfMoreThan10CmIsRejectedBySeed003sRule) {
  SafetyFilterConfig cfg;
  cfg.jump.joint_threshold_rad = 2.0;  // only the Cartesian check can see it
  Sim sim(cfg);
  sim.start();
  const size_t lsp = sim.index("LShoulderPitch");
  auto q = sim.robot.q;
  for (int k = 0; k < 10; ++k) {
    sim.target_and_command(q);
    sim.advance(33 * kMs);
  }
  // 0.2 rad of shoulder pitch moves the wrist ~3 cm: accepted; 0.9 rad ~14 cm: rejected
  EXPECT_EQ(sim.target_and_command(with(q, lsp, q[lsp] - 0.2)), Verdict::accepted);
  EXPECT_EQ(sim.target_and_command(with(q, lsp, q[lsp] - 1.1)), Verdict::cartesian_jump);
  EXPECT_NE(sim.sut->last_rejection().find("left_arm"), std::string::npos)
      << sim.sut->last_rejection();
  EXPECT_EQ(sim.sut->counter(Kind::cartesian_jump_rejected), 1u);
  EXPECT_TRUE(sim.sut->missing_chains().empty());
  Sim head(cfg, "head_2dof");
  EXPECT_EQ(head.sut->missing_chains().size(), 2u) << "a head has no arms: nothing to check";
}

}  // namespace
}  // namespace mimic::safety_filter
