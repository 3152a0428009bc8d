// The safety filter's modes and commands through SafetyFilter, in simulated time (sim.hpp): start,
// activation, stale input, e-stop, deadman, robot state, walking, limits, configuration. Every
// command the tests see is also checked against the limits.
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

TEST(SafetyFilterTest, CommandsNothingBeforeTheRobotReportsItsState) {
  Sim sim;
  for (int k = 0; k < 50; ++k) {
    sim.target_and_command(sim.robot.q);
    EXPECT_EQ(sim.sut->command(sim.now), nullptr);
    sim.now += 10 * kMs;
  }
  EXPECT_EQ(sim.sut->mode(), Mode::waiting_robot);
  EXPECT_EQ(sim.sut->code(), kStale);
  EXPECT_NE(sim.sut->reason(sim.now).find("joint_state"), std::string::npos);
  EXPECT_FALSE(sim.sut->walk(sim.now));
}

TEST(SafetyFilterTest, HoldsTheMeasuredStartUntilTheFirstTarget) {
  Sim sim;
  sim.robot.q = with(sim.robot.q, sim.index("HeadYaw"), 0.7);
  const Command* c = sim.start();
  ASSERT_NE(c, nullptr);
  EXPECT_DOUBLE_EQ(c->positions[sim.index("HeadYaw")], 0.7);
  sim.advance(3000 * kMs);
  EXPECT_EQ(sim.sut->mode(), Mode::waiting_target) << "no safe-posture move before any target";
  EXPECT_EQ(sim.sut->code(), kHolding);
  EXPECT_DOUBLE_EQ(sim.latest[sim.index("HeadYaw")], 0.7);
  EXPECT_EQ(sim.latest.size(), 26u);
}

TEST(SafetyFilterTest, ActivationBlendsFromTheMeasuredStateWithoutAJump) {
  SafetyFilterConfig cfg;
  cfg.ramp.ramp_time_s = 1.0;
  Sim sim(cfg);
  sim.start();
  const size_t hy = sim.index("HeadYaw"), lsp = sim.index("LShoulderPitch");
  auto target = sim.robot.q;
  target[hy] = 1.2;    // far from the start (0)
  target[lsp] = -0.5;  // start 1.4
  std::vector<double> first;
  for (int k = 0; k < 150; ++k) {  // 30 Hz targets for 5 s
    sim.target_and_command(target);
    if (k == 0) {
      first = sim.latest;
      EXPECT_TRUE(sim.sut->ramping(sim.now));
      EXPECT_EQ(sim.sut->code(), kLimited);
    }
    sim.advance(33 * kMs);
  }
  // the first command is where the robot is (within one step), not at the target
  EXPECT_LT(std::fabs(first[hy] - 0.0), 0.01);
  EXPECT_LT(std::fabs(first[lsp] - 1.4), 0.01);
  EXPECT_NEAR(sim.latest[hy], 1.2, 1e-3) << "the ramp ends at the target";
  EXPECT_NEAR(sim.latest[lsp], -0.5, 1e-3);
  EXPECT_EQ(sim.sut->code(), kOk);
}

TEST(SafetyFilterTest, JointsNeverTargetedKeepTheirLastCommand) {
  Sim sim;
  sim.robot.q = with(sim.robot.q, sim.index("LShoulderPitch"), 0.3);
  sim.start();
  const std::vector<std::string> head{"HeadYaw", "HeadPitch"};
  for (int k = 0; k < 100; ++k) {
    EXPECT_EQ(sim.target(head, {0.4, 0.1}), Verdict::accepted);
    sim.command();
    sim.advance(33 * kMs);
  }
  EXPECT_NEAR(sim.latest[sim.index("HeadYaw")], 0.4, 1e-3);
  EXPECT_NEAR(sim.latest[sim.index("HeadPitch")], 0.1, 1e-3);
  EXPECT_DOUBLE_EQ(sim.latest[sim.index("LShoulderPitch")], 0.3);
  EXPECT_DOUBLE_EQ(sim.latest[sim.index("RKneePitch")], sim.robot.q[sim.index("RKneePitch")]);
}

TEST(SafetyFilterTest, StaleInputHoldsAfterTheConfiguredTimeThenMovesToTheSafePosture) {
  SafetyFilterConfig cfg;
  cfg.watchdog.hold_after_s = 0.2;
  cfg.watchdog.safe_after_s = 2.0;
  cfg.watchdog.safe_posture = "crouch";
  Sim sim(cfg);
  sim.start();
  const size_t hy = sim.index("HeadYaw");
  double yaw = 0;
  int64_t last_target = 0;
  for (int k = 0; k < 90; ++k) {  // moving at 0.9 rad/s
    yaw += 0.03;
    sim.target_and_command(with(sim.robot.q, hy, yaw));
    last_target = sim.now;
    sim.advance(33 * kMs);
  }
  // step 1 ms at a time and see when the mode changes
  while (sim.sut->mode() == Mode::following) sim.advance(1 * kMs), sim.command();
  const double hold_s = static_cast<double>(sim.now - last_target) * 1e-9;
  EXPECT_NEAR(hold_s, 0.2, 0.0015) << "hold after hold_after_s";
  EXPECT_EQ(sim.sut->mode(), Mode::holding);
  EXPECT_EQ(sim.sut->counter(Kind::stale_hold), 1u);
  sim.advance(300 * kMs);
  const auto held = sim.latest;
  sim.advance(500 * kMs);
  EXPECT_EQ(sim.latest, held) << "stopped and holding";
  while (sim.sut->mode() == Mode::holding) sim.advance(1 * kMs), sim.command();
  EXPECT_NEAR(static_cast<double>(sim.now - last_target) * 1e-9, 2.0, 0.0015);
  EXPECT_EQ(sim.sut->mode(), Mode::safe_posture);
  EXPECT_EQ(sim.sut->code(), kStale);
  sim.advance(8000 * kMs);
  const auto crouch = sim.profile().posture("crouch").value();
  for (size_t i = 0; i < sim.n(); ++i) EXPECT_NEAR(sim.latest[i], crouch[i], 1e-6) << sim.names[i];
  // fresh targets: back to following, blended (the command checks above would catch a jump)
  for (int k = 0; k < 60; ++k) {
    sim.target_and_command(with(sim.robot.q, hy, 0.1));
    sim.advance(33 * kMs);
  }
  EXPECT_EQ(sim.sut->mode(), Mode::following);
  EXPECT_NEAR(sim.latest[hy], 0.1, 1e-3);
}

TEST(SafetyFilterTest, EstopLatchesUntilAnExplicitResetAndWinsOverEverything) {
  Sim sim;
  sim.start();
  const size_t hy = sim.index("HeadYaw");
  double yaw = 0;
  auto follow = [&](int n) {
    for (int k = 0; k < n; ++k) {
      yaw = std::min(yaw + 0.03, 2.0);
      sim.target_and_command(with(sim.robot.q, hy, yaw));
      sim.advance(33 * kMs);
    }
  };
  follow(60);
  EXPECT_EQ(sim.sut->on_estop(estop_msg(true, false, false, "test", "button"), sim.now),
            EStopLatch::Change::engaged);
  sim.command();
  EXPECT_EQ(sim.sut->code(), kEstopped);
  EXPECT_NE(sim.sut->reason(sim.now).find("test"), std::string::npos);
  for (size_t i = 0; i < sim.n(); ++i)
    EXPECT_DOUBLE_EQ(sim.latest[i], sim.robot.q[i]) << "holds the measured position";
  const double held = sim.latest[hy];
  follow(30);
  EXPECT_DOUBLE_EQ(sim.latest[hy], held) << "targets do not move it";
  EXPECT_EQ(sim.sut->on_estop(estop_msg(false, false), sim.now), EStopLatch::Change::none)
      << "engage=false alone is no reset";
  EXPECT_EQ(sim.sut->on_estop(estop_msg(true, true), sim.now), EStopLatch::Change::none)
      << "engage wins over reset in one message";
  EXPECT_EQ(sim.sut->on_estop(estop_msg(false, false, true), sim.now),
            EStopLatch::Change::enable_refused)
      << "no enable while latched";
  follow(30);
  EXPECT_TRUE(sim.sut->estop_latched());
  EXPECT_DOUBLE_EQ(sim.latest[hy], held);
  EXPECT_EQ(sim.sut->walk(sim.now)->forward_mps, 0.0);
  EXPECT_EQ(sim.sut->on_estop(estop_msg(false, true), sim.now), EStopLatch::Change::reset);
  follow(30);
  EXPECT_EQ(sim.sut->mode(), Mode::disabled) << "a reset does not restart (ISO 13850)";
  EXPECT_EQ(sim.sut->code(), kHolding);
  EXPECT_DOUBLE_EQ(sim.latest[hy], held) << "targets do not move it before an enable";
  EXPECT_EQ(sim.sut->walk(sim.now)->forward_mps, 0.0);
  EXPECT_EQ(sim.sut->on_estop(estop_msg(false, false, true), sim.now), EStopLatch::Change::enabled);
  sim.command();
  EXPECT_TRUE(sim.sut->ramping(sim.now)) << "recovery blends from the measured state";
  follow(60);
  EXPECT_NEAR(sim.latest[hy], 2.0, 1e-3) << "following again";
  EXPECT_GT(sim.latest[hy], held + 0.1);
  EXPECT_EQ(sim.sut->counter(Kind::estop), 1u);
}

TEST(SafetyFilterTest, ReleasingTheDeadmanStopsMotion) {
  SafetyFilterConfig cfg;
  cfg.deadman.button = "right_shoulder";
  cfg.deadman.modes = {};  // in every mode
  Sim sim(cfg);
  sim.start();
  const size_t hy = sim.index("HeadYaw");
  const uint32_t held = 1u << 10;
  double t = 0;
  auto follow = [&](int n, uint32_t buttons) {
    for (int k = 0; k < n; ++k) {
      t += 0.033;
      sim.sut->on_gamepad(7, true, buttons, sim.now);
      sim.target_and_command(with(sim.robot.q, hy, 1.5 * std::sin(2 * t)));
      sim.advance(33 * kMs);
    }
  };
  follow(30, 0);
  EXPECT_EQ(sim.sut->mode(), Mode::deadman);
  EXPECT_DOUBLE_EQ(sim.latest[hy], 0.0) << "no motion without the deadman";
  follow(90, held);
  EXPECT_EQ(sim.sut->mode(), Mode::following);
  follow(1, 0);  // released while moving
  EXPECT_EQ(sim.sut->code(), kDeadman);
  // a controlled stop: within v_max/a_max (0.21 s) the command no longer moves
  sim.advance(300 * kMs);
  const double stopped = sim.latest[hy];
  follow(30, 0);
  EXPECT_DOUBLE_EQ(sim.latest[hy], stopped);
  follow(60, held);
  EXPECT_NE(sim.latest[hy], stopped);
  // the gamepad goes silent while held: that releases it too
  for (int k = 0; k < 30; ++k) {
    t += 0.033;
    sim.target_and_command(with(sim.robot.q, hy, 1.5 * std::sin(2 * t)));
    sim.advance(33 * kMs);
  }
  EXPECT_EQ(sim.sut->mode(), Mode::deadman);
  EXPECT_NE(sim.sut->reason(sim.now).find("no live gamepad"), std::string::npos);
  EXPECT_EQ(sim.sut->counter(Kind::deadman), 3u) << "at start, on release, on silence";
}

TEST(SafetyFilterTest, TheShippedDeadmanMustBeHeldInGamepadModeAndInUnknownModesOnly) {
  Sim sim;  // defaults = the shipped config: right_shoulder in mode gamepad
  ASSERT_EQ(SafetyFilterConfig{}.deadman.button, "right_shoulder");
  sim.start();
  const size_t hy = sim.index("HeadYaw");
  auto follow = [&](uint8_t mode, int n, uint32_t buttons) {
    sim.target_mode = mode;
    for (int k = 0; k < n; ++k) {
      sim.sut->on_gamepad(7, true, buttons, sim.now);
      sim.target_and_command(with(sim.robot.q, hy, 0.5));
      sim.advance(33 * kMs);
    }
  };
  follow(msg::MODE_GAMEPAD, 30, 0);
  EXPECT_EQ(sim.sut->mode(), Mode::deadman) << "gamepad mode, R not held";
  EXPECT_DOUBLE_EQ(sim.latest[hy], 0.0);
  EXPECT_EQ(sim.sut->walk(sim.now)->forward_mps, 0.0);
  follow(msg::MODE_GAMEPAD, 60, 1u << msg::BUTTON_RIGHT_SHOULDER);
  EXPECT_EQ(sim.sut->mode(), Mode::following) << "gamepad mode, R held";
  EXPECT_NEAR(sim.latest[hy], 0.5, 1e-3);
  follow(9, 30, 0);
  EXPECT_EQ(sim.sut->mode(), Mode::deadman) << "an unknown mode needs the deadman too (fail safe)";
  follow(msg::MODE_FULL_BODY, 60, 0);
  EXPECT_EQ(sim.sut->mode(), Mode::following) << "full-body teleoperation: no pad in hand";
}

TEST(SafetyFilterTest, ARobotThatStopsReportingIsHeld) {
  Sim sim;
  sim.start();
  for (int k = 0; k < 30; ++k) {
    sim.target_and_command(sim.robot.q);
    sim.advance(33 * kMs);
  }
  sim.report_state = false;
  for (int k = 0; k < 30; ++k) {
    sim.target_and_command(sim.robot.q);
    sim.advance(33 * kMs);
  }
  EXPECT_EQ(sim.sut->mode(), Mode::robot_stale);
  EXPECT_EQ(sim.sut->code(), kStale);
  EXPECT_EQ(sim.sut->counter(Kind::joint_state_stale), 1u);
  sim.report_state = true;
  sim.advance(100 * kMs);
  sim.target_and_command(sim.robot.q);
  EXPECT_EQ(sim.sut->mode(), Mode::following);
}

TEST(SafetyFilterTest, RefusesJointStatesItCannotTrust) {
  Sim sim;
  static const std::vector<double> none;
  auto q = sim.robot.q;
  EXPECT_FALSE(sim.sut->on_joint_state({"bimanual", sim.names, q, none}, sim.now));
  EXPECT_FALSE(sim.sut->on_joint_state({"nao_v5", {"HeadYaw"}, {0.0}, none}, sim.now));
  EXPECT_FALSE(sim.sut->on_joint_state({"nao_v5", sim.names, with(q, 3, kNaN), none}, sim.now));
  EXPECT_EQ(sim.sut->command(sim.now), nullptr) << "still blind";
  EXPECT_EQ(sim.sut->counter(Kind::joint_state_rejected), 3u);
  // any order, extra joints, no velocities: fine
  std::vector<std::string> names(sim.names.rbegin(), sim.names.rend());
  std::vector<double> pos(q.rbegin(), q.rend());
  names.push_back("RFinger11");
  pos.push_back(0.0);
  EXPECT_TRUE(sim.sut->on_joint_state({"nao_v5", names, pos, none}, sim.now));
  const Command* c = sim.sut->command(sim.now);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->positions, q);
}

TEST(SafetyFilterTest, CommandsCarryTheSourceStampOfTheirTarget) {
  Sim sim;
  sim.start();
  EXPECT_EQ(sim.latest.size(), 26u);
  static const std::vector<double> none;
  EXPECT_EQ(
      sim.sut->on_target({"nao_v5", sim.names, sim.robot.q, none, 1.0, 1, 123456789}, sim.now),
      Verdict::accepted);
  EXPECT_EQ(sim.command()->source_stamp_ns, 123456789);
  sim.advance(50 * kMs);
  EXPECT_EQ(sim.command()->source_stamp_ns, 123456789) << "ticks carry the newest target's stamp";
}

TEST(SafetyFilterTest, WalkingIsClippedAccelerationLimitedAndZeroedWhenItMustStop) {
  Sim sim;
  sim.start();
  EXPECT_TRUE(sim.sut->on_walk_target("nao_v5", 1.0, -1.0, 3.0, 5, sim.now));
  EXPECT_EQ(sim.sut->counter(Kind::walk_clipped), 1u);
  double fwd = 0;
  for (int k = 0; k < 100; ++k) {
    sim.now += 10 * kMs;
    sim.send_state();
    sim.sut->on_walk_target("nao_v5", 1.0, -1.0, 3.0, 5, sim.now);
    const auto w = sim.sut->walk(sim.now);
    ASSERT_TRUE(w);
    EXPECT_LE(w->forward_mps - fwd, 0.5 * 0.01 + 1e-12) << "acceleration limit";
    fwd = w->forward_mps;
    EXPECT_LE(std::fabs(w->side_mps), 0.05);
    EXPECT_LE(std::fabs(w->turn_radps), 0.5);
  }
  EXPECT_DOUBLE_EQ(fwd, 0.1);
  EXPECT_DOUBLE_EQ(sim.sut->walk(sim.now)->side_mps, -0.05);
  sim.send_state();
  EXPECT_FALSE(sim.sut->on_walk_target("nao_v5", kNaN, 0, 0, 5, sim.now));
  EXPECT_FALSE(sim.sut->on_walk_target("bimanual", 0.1, 0, 0, 5, sim.now));
  sim.now += 250 * kMs;
  sim.send_state();
  EXPECT_DOUBLE_EQ(sim.sut->walk(sim.now)->forward_mps, 0.0) << "stale walk target";
  sim.sut->on_walk_target("nao_v5", 0.1, 0, 0, 5, sim.now);
  sim.sut->on_estop(estop_msg(true, false), sim.now);
  EXPECT_DOUBLE_EQ(sim.sut->walk(sim.now)->forward_mps, 0.0) << "e-stop";
}

TEST(SafetyFilterTest, ClippedCommandsAreReportedAsLimited) {
  SafetyFilterConfig cfg;
  cfg.ramp.enabled = false;
  cfg.kalman.enabled = false;
  cfg.moving_average.enabled = false;
  cfg.jump.joint_enabled = false;
  cfg.jump.cartesian_enabled = false;
  Sim sim(cfg);
  sim.start();
  const size_t hy = sim.index("HeadYaw");
  sim.target_and_command(sim.robot.q);
  sim.advance(20 * kMs);
  sim.target_and_command(with(sim.robot.q, hy, 5.0));  // beyond the limit, and far
  EXPECT_EQ(sim.sut->code(), kLimited);
  EXPECT_GE(sim.sut->counter(Kind::clip_position), 1u);
  EXPECT_GE(sim.sut->counter(Kind::clip_velocity), 1u);
  EXPECT_NE(sim.sut->reason(sim.now).find("HeadYaw"), std::string::npos)
      << sim.sut->reason(sim.now);
  for (int k = 0; k < 100; ++k) {
    sim.target_and_command(with(sim.robot.q, hy, 5.0));
    sim.advance(10 * kMs);
  }
  EXPECT_NEAR(sim.latest[hy], sim.sut->limits()[hy].upper, 1e-9);
  EXPECT_GT(sim.sut->interventions(), 3u);
}

TEST(SafetyFilterTest, BadConfigurationsAreErrorsThatSayWhat) {
  const auto nao = test::load_profile();
  auto err = [&](SafetyFilterConfig c) {
    auto f = SafetyFilter::create(nao, c);
    return f ? std::string() : f.error().message;
  };
  SafetyFilterConfig c;
  c.watchdog.safe_posture = "dance";
  EXPECT_NE(err(c).find("dance"), std::string::npos);
  c = {};
  c.jump.joint_overrides = {{"Tail", 0.1}};
  EXPECT_NE(err(c).find("'Tail' is not a joint of nao_v5"), std::string::npos) << err(c);
  c.jump.joint_overrides = {{"HeadYaw", -1.0}};
  EXPECT_NE(err(c).find("jump.joint_overrides.HeadYaw: the threshold must be > 0"),
            std::string::npos)
      << err(c);
  c = {};
  c.watchdog.safe_after_s = 0.1;
  EXPECT_NE(err(c).find("safe_after_s"), std::string::npos);
  c = {};
  c.deadman.modes = {"gamepad", "dancing"};
  EXPECT_NE(err(c).find("deadman.modes: unknown mode 'dancing'"), std::string::npos) << err(c);
  c = {};
  c.jump.joint_overrides = {{"LHand", 1.5}};
  c.watchdog.safe_after_s = 0;
  c.deadman.button = "left_shoulder";
  EXPECT_EQ(err(c), "");
}

// A smooth motion well inside every limit (around mid-range, 20 % of the range, 0.72 Hz), at
// 120 Hz, is passed through: no intervention.
// A smooth feasible motion (peaks at 3.8 rad/s on HeadYaw) passes without intervention. With the
// overshoot bound on (the default), its only intervention is the braking that bound asks for
// near each turning point (goal_braked: v^2 / (2 a_max) - goal_overshoot_rad of lag at speed v).
void smooth_motion_is_not_limited(SafetyFilterConfig cfg, bool bound) {
  cfg.ramp.enabled = false;
  if (!bound) cfg.limits.goal_overshoot_rad = 10;  // no bound on the overshoot
  Sim sim(cfg);
  sim.start();
  auto frame = [&](int k) {
    std::vector<double> q(sim.n());
    for (size_t i = 0; i < q.size(); ++i) {
      const auto& j = sim.profile().joints()[i];
      const double mid = 0.5 * (j.lower_rad + j.upper_rad);
      q[i] = mid + 0.2 * j.range() * std::sin(2 * M_PI * 6 * k / 1000.0 + static_cast<double>(i));
    }
    return q;
  };
  for (int k = 0; k < 240; ++k) {  // 2 s: filters settle
    sim.target_and_command(frame(k));
    sim.advance(8'333'333);
  }
  const auto before = sim.sut->counters();
  std::string first;
  for (int k = 240; k < 1440; ++k) {
    const uint64_t n0 = sim.sut->interventions();
    sim.target_and_command(frame(k));
    if (sim.sut->interventions() != n0 && first.empty()) first = sim.sut->reason(sim.now);
    sim.advance(8'333'333);
  }
  for (size_t i = 0; i < kKindCount; ++i) {
    const Kind kind = static_cast<Kind>(i);
    if (bound && kind == Kind::goal_braked) {
      EXPECT_GT(sim.sut->counters()[i] - before[i], 0u)
          << "the bound brakes near the turning points";
      continue;
    }
    // ... and catching up after it, at the velocity and acceleration limits
    if (bound && (kind == Kind::clip_velocity || kind == Kind::clip_acceleration)) continue;
    EXPECT_EQ(sim.sut->counters()[i] - before[i], 0u)
        << kind_name(static_cast<Kind>(i)) << ": " << first;
  }
}

TEST(SafetyFilterTest, ASmoothFeasibleMotionPassesWithoutInterventionLimitsOnly) {
  SafetyFilterConfig cfg;
  cfg.kalman.enabled = false;
  cfg.moving_average.enabled = false;
  smooth_motion_is_not_limited(cfg, false);
  smooth_motion_is_not_limited(cfg, true);
}

TEST(SafetyFilterTest, ASmoothFeasibleMotionPassesWithoutInterventionFullChain) {
  SafetyFilterConfig cfg;
  cfg.moving_average.input_rate_hz = 120;
  smooth_motion_is_not_limited(cfg, false);
  smooth_motion_is_not_limited(cfg, true);
}

}  // namespace
}  // namespace mimic::safety_filter
