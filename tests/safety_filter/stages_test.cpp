// The safety filter's stages one by one, without DDS (the same split as
// components/safety_filter/include/mimic/safety_filter/: moving average, limiter, deadman, target
// checks, jumps, smoothing, modes, walking).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mimic/msg/all.hpp"
#include "mimic/msg/buttons.hpp"
#include "mimic/safety_filter/deadman.hpp"
#include "mimic/safety_filter/filter.hpp"
#include "mimic/safety_filter/jump.hpp"
#include "mimic/safety_filter/limiter.hpp"
#include "mimic/safety_filter/mode.hpp"
#include "mimic/safety_filter/moving_average.hpp"
#include "mimic/safety_filter/smoothing.hpp"
#include "mimic/safety_filter/target_check.hpp"
#include "mimic/safety_filter/walk.hpp"
#include "sim.hpp"

namespace mimic::safety_filter {
namespace {

using test::kMs;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- moving average (eq. 1) ----

TEST(MovingAverageTest, WindowFromTheCutoffFormulaIsThreeAt30HzAnd5Hz) {
  EXPECT_NEAR(moving_average_window_exact(5, 30), 2.8396, 1e-4);
  EXPECT_EQ(moving_average_window(5, 30), 3);
  EXPECT_EQ(moving_average_window(5, 120), 11);
  EXPECT_EQ(moving_average_window(5, 60), 5);
  EXPECT_EQ(moving_average_window(100, 30), 1)
      << "a cut-off above the rate leaves the signal alone";
}

TEST(MovingAverageTest, AveragesTheLastNSamplesPerChannelAndStartsAtTheFirst) {
  MovingAverage sut(2, 3);
  EXPECT_DOUBLE_EQ(sut.push(0, 3.0), 3.0);
  EXPECT_DOUBLE_EQ(sut.push(0, 6.0), 4.0);
  EXPECT_DOUBLE_EQ(sut.push(0, 9.0), 6.0);
  EXPECT_DOUBLE_EQ(sut.push(0, 12.0), 9.0);
  EXPECT_DOUBLE_EQ(sut.push(1, -1.0), -1.0) << "channels are independent";
  sut.reset(0);
  EXPECT_DOUBLE_EQ(sut.push(0, 100.0), 100.0);
}

// ---- limiter ----

JointLimits head_yaw() { return JointLimits{-2.0857, 2.0857, 8.26797, 40.0}; }

TEST(LimiterTest, AFeasibleTrajectoryPassesUnchanged) {
  const JointLimits l = head_yaw();
  LimiterState s{0.0, 0.0};
  for (int k = 1; k <= 100; ++k) {
    const double t = k * 0.01;
    LimiterInput in;
    in.p_des = 0.5 * std::sin(2 * t);  // 1 rad/s, 2 rad/s^2 at most
    in.v_des = 1.0 * std::cos(2 * t);
    in.q_meas = s.q;
    const uint8_t f = limit_step(l, in, s);
    // the first steps ask for an instant 1 rad/s (v_des from rest): they are shaped, then it
    // follows
    if (k > 10) {
      EXPECT_NEAR(s.q, in.p_des, 1e-6) << k;
      EXPECT_EQ(f & (kLimitPosition | kLimitVelocity), 0) << k;
    }
  }
}

TEST(LimiterTest, AFarGoalIsReachedWithoutOvershootWithinTheLimits) {
  const JointLimits l = head_yaw();
  LimiterState s{-1.5, 0.0};
  double prev_v = 0, max_q = -10;
  for (int k = 0; k < 300; ++k) {
    LimiterInput in;
    in.p_des = 1.5;
    in.q_meas = s.q;
    const double q0 = s.q;
    limit_step(l, in, s);
    const double v = (s.q - q0) / 0.01;
    EXPECT_LE(std::fabs(v), l.v_max + 1e-9);
    EXPECT_LE(std::fabs(v - prev_v), l.a_max * 0.01 + 1e-9);
    prev_v = v;
    max_q = std::max(max_q, s.q);
  }
  EXPECT_NEAR(s.q, 1.5, 1e-6);
  EXPECT_LE(max_q, 1.5 + 1e-9) << "no overshoot";
}

TEST(LimiterTest, BrakesBeforeThePositionLimitInsteadOfHittingIt) {
  const JointLimits l = head_yaw();
  LimiterState s{0.0, 8.0};  // fast towards the upper limit
  double prev_v = s.v;
  for (int k = 0; k < 100; ++k) {
    LimiterInput in;
    in.p_des = 5.0;  // beyond the limit
    in.v_des = 8.0;
    in.q_meas = s.q;
    const double q0 = s.q;
    const uint8_t f = limit_step(l, in, s);
    EXPECT_EQ(f & kLimitOverride, 0);
    const double v = (s.q - q0) / 0.01;
    EXPECT_LE(std::fabs(v - prev_v), l.a_max * 0.01 + 1e-9) << k;
    EXPECT_LE(s.q, l.upper);
    prev_v = v;
  }
  EXPECT_NEAR(s.q, l.upper, 1e-6);
}

TEST(LimiterTest, NeverRunsAheadOfAStuckRobot) {
  const JointLimits l = head_yaw();
  LimiterState s{0.0, 0.0};
  for (int k = 0; k < 50; ++k) {
    LimiterInput in;
    in.p_des = 2.0;
    in.q_meas = 0.0;  // the robot does not move
    limit_step(l, in, s);
    EXPECT_LE(s.q, l.v_max * 0.01 + 1e-12);
  }
  EXPECT_NEAR(s.q, l.v_max * 0.01, 1e-9) << "waits at v_max*T ahead";
}

TEST(LimiterTest, BrakingSpeedStopsExactlyAtTheDistance) {
  // From braking_speed(d), decelerating at a_max per step never passes d.
  for (double d : {0.001, 0.01, 0.3, 2.0}) {
    double v = braking_speed(d, 40, 0.01), x = 0;
    while (v > 0) {
      x += v * 0.01;
      v = std::max(0.0, v - 40 * 0.01);
    }
    EXPECT_LE(x, d + 1e-12);
  }
}

// ---- deadman ----

TEST(DeadmanTest, AnyLivePadHoldingTheButtonCounts) {
  DeadmanTracker sut(static_cast<int>(*msg::button_bit("right_shoulder")), 500 * kMs);
  EXPECT_EQ(*msg::button_bit("right_shoulder"), 10u);
  EXPECT_FALSE(msg::button_bit("bogus"));
  EXPECT_FALSE(sut.held(0)) << "no gamepad yet";
  sut.on_gamepad(1, true, 1u << 10, 0);
  EXPECT_TRUE(sut.held(100 * kMs));
  sut.on_gamepad(2, true, 0, 10 * kMs);
  EXPECT_TRUE(sut.held(100 * kMs)) << "pad 1 still holds it";
  sut.on_gamepad(1, true, 0, 20 * kMs);  // newest sample of pad 1 wins
  EXPECT_FALSE(sut.held(100 * kMs));
  sut.on_gamepad(2, true, 1u << 10, 30 * kMs);
  EXPECT_TRUE(sut.held(100 * kMs));
  EXPECT_FALSE(sut.held(531 * kMs)) << "pad 2 went silent";
  sut.on_gamepad(2, false, 1u << 10, 600 * kMs);
  EXPECT_FALSE(sut.held(600 * kMs)) << "a disconnected pad does not count";
  EXPECT_TRUE(DeadmanTracker().held(0)) << "no deadman configured";
}

// ---- target checks and the tracking gate (seed 002) ----

struct TargetFixture {
  std::vector<std::string> names{"HeadYaw", "HeadPitch"};
  std::vector<double> q{0.1, -0.2}, v{};
  TargetView view(std::string_view robot = "nao_v5") const { return {robot, names, q, v}; }
};

TEST(TargetCheckTest, MapsNamesToProfileOrderAndRefusesWhatItCannotTrust) {
  TargetCheck sut("nao_v5", {"HeadPitch", "HeadYaw", "LHand"}, GateConfig{});
  TargetFixture t;
  Rejection r;
  ASSERT_EQ(sut.check(t.view(), r), Verdict::accepted);
  EXPECT_EQ(sut.indices(), (std::vector<size_t>{1, 0}));
  EXPECT_EQ(sut.check(t.view("pepper"), r), Verdict::wrong_robot);
  EXPECT_EQ(r.kind, Kind::robot_rejected);
  EXPECT_NE(r.why.find("'pepper'"), std::string::npos) << r.why;
  t.names = {"HeadYaw", "Tail"};
  EXPECT_EQ(sut.check(t.view(), r), Verdict::unknown_joint);
  EXPECT_EQ(r.kind, Kind::name_rejected);
  t.names = {"HeadYaw", "HeadYaw"};
  EXPECT_EQ(sut.check(t.view(), r), Verdict::malformed);
  EXPECT_EQ(r.why, "joint_target names a joint twice");
  t.names = {"HeadYaw"};
  EXPECT_EQ(sut.check(t.view(), r), Verdict::malformed) << "2 positions for 1 name";
  t.names = {"HeadYaw", "HeadPitch"};
  t.q = {kNaN, 0};
  EXPECT_EQ(sut.check(t.view(), r), Verdict::non_finite);
  EXPECT_EQ(r.kind, Kind::nan_rejected);
  t.q = {0, kAbsurdValue * 2};
  EXPECT_EQ(sut.check(t.view(), r), Verdict::non_finite) << "absurd, not a joint angle";
  t.q = {0, 0};
  t.v = {0, kInf};
  EXPECT_EQ(sut.check(t.view(), r), Verdict::non_finite);
  t.v = {};
  ASSERT_EQ(sut.check(t.view(), r), Verdict::accepted);
  EXPECT_EQ(sut.indices(), (std::vector<size_t>{1, 0})) << "the mapping survives refusals";
}

TEST(TargetCheckTest, TheGateRefusesLowConfidenceAndSeveralPersonsUnlessDisabled) {
  GateConfig g;
  g.min_confidence = 0.5;
  g.max_persons = 1;
  TargetCheck sut("nao_v5", {"HeadYaw", "HeadPitch"}, g);
  TargetFixture t;
  auto view = t.view();
  Rejection r;
  EXPECT_EQ(sut.gate(view, r), Verdict::accepted);
  view.tracking_confidence = 0.4;
  EXPECT_EQ(sut.gate(view, r), Verdict::gate);
  EXPECT_EQ(r.why, "tracking untrustworthy: confidence 0.40 < 0.50");
  view.tracking_confidence = 1;
  view.persons_in_view = 2;
  EXPECT_EQ(sut.gate(view, r), Verdict::gate);
  EXPECT_EQ(r.why, "tracking untrustworthy: 2 persons in view (max 1)");
  view.persons_in_view = 0;
  EXPECT_EQ(sut.gate(view, r), Verdict::accepted) << "0 persons = unknown (a headset)";
  g.enabled = false;
  view.tracking_confidence = 0;
  EXPECT_EQ(TargetCheck("nao_v5", {"HeadYaw"}, g).gate(view, r), Verdict::accepted);
}

// ---- jumps (seed 003) ----

TEST(JumpDetectorTest, ASpikeCostsOneFrameAndAStepIsHeldUntilItSettles) {
  const auto nao = test::load_profile();
  JumpConfig cfg;
  cfg.cartesian_enabled = false;
  cfg.settle_frames = 3;
  std::vector<double> thr(nao.joint_names().size(), cfg.joint_threshold_rad);
  const size_t hy = *nao.index("HeadYaw");
  thr[hy] = 0.2;  // an override
  JumpDetector sut(nao, cfg, thr);
  sut.restart(std::vector<double>(nao.joint_names().size(), 0.0));
  const std::vector<size_t> idx{hy};
  auto target = [&](double q) {
    const std::vector<double> p{q};
    auto r = sut.check(idx, p);
    if (r.verdict == Verdict::accepted || r.settled) sut.accept(idx, p);
    return r;
  };
  EXPECT_EQ(target(0.0).verdict, Verdict::accepted);
  EXPECT_EQ(target(0.15).verdict, Verdict::accepted);
  auto spike = target(0.5);
  EXPECT_EQ(spike.verdict, Verdict::joint_jump);
  EXPECT_EQ(spike.why, "jump of 0.350 rad on HeadYaw (threshold 0.200)");
  EXPECT_FALSE(sut.holding()) << "one frame is a spike";
  EXPECT_EQ(target(0.16).verdict, Verdict::accepted) << "the return from a spike is accepted";
  // a step to 0.6 that lasts: held from its second frame, accepted after 3 more
  EXPECT_EQ(target(0.6).verdict, Verdict::joint_jump);
  auto held = target(0.6);
  EXPECT_EQ(held.verdict, Verdict::joint_jump);
  EXPECT_TRUE(sut.holding());
  EXPECT_NE(held.why.find("holding until the new level has lasted 3 targets"), std::string::npos);
  EXPECT_FALSE(target(0.6).settled);
  auto settled = target(0.6);
  EXPECT_TRUE(settled.settled);
  EXPECT_FALSE(sut.holding());
  EXPECT_EQ(target(0.65).verdict, Verdict::accepted) << "the new level is the reference";
  sut.restart(std::vector<double>(nao.joint_names().size(), 0.0));
  EXPECT_EQ(target(-1.0).verdict, Verdict::accepted) << "a restarted stream has no reference";
}

TEST(JumpDetectorTest, AWristMovingMoreThanTheCartesianThresholdIsAJump) {
  const auto nao = test::load_profile();
  JumpConfig cfg;
  cfg.joint_enabled = false;
  JumpDetector sut(nao, cfg, std::vector<double>(nao.joint_names().size(), 10.0));
  ASSERT_TRUE(sut.missing_chains().empty());
  sut.restart(std::vector<double>(nao.joint_names().size(), 0.0));
  const std::vector<size_t> idx{*nao.index("LShoulderPitch")};
  EXPECT_EQ(sut.check(idx, {0.0}).verdict, Verdict::accepted);
  sut.accept(idx, {0.0});
  const auto r = sut.check(idx, {1.0});  // ~1 rad at the shoulder: the wrist moves > 10 cm
  EXPECT_EQ(r.verdict, Verdict::cartesian_jump);
  EXPECT_NE(r.why.find("left_arm tip moved"), std::string::npos) << r.why;
}

// ---- smoothing (seed 004) ----

TEST(SmootherTest, AveragesThenFiltersAndExtrapolatesTheGoalUpToTheHorizon) {
  SafetyFilterConfig cfg;
  cfg.moving_average.window = 2;
  cfg.kalman.enabled = false;  // the average alone: exact figures
  const std::vector<JointLimits> lim{{-2, 2, 10, 100}};
  Smoother sut(cfg, lim);
  bool fault = false;
  EXPECT_FALSE(sut.targeted(0));
  sut.update(0, 1.0, 0, 10 * kMs, fault);
  sut.update(0, 1.2, 0, 20 * kMs, fault);  // average 1.1, velocity (1.1 - 1.0) / 0.01
  EXPECT_FALSE(fault);
  EXPECT_TRUE(sut.targeted(0));
  double p = 0, v = 0;
  sut.goal(0, 20 * kMs, p, v);
  EXPECT_NEAR(p, 1.1, 1e-12);
  EXPECT_NEAR(v, 10.0, 1e-9);
  sut.goal(0, 30 * kMs, p, v);
  EXPECT_NEAR(p, 1.2, 1e-9) << "extrapolated 10 ms";
  sut.goal(0, 20 * kMs + seconds_to_ns(cfg.kalman.max_prediction_s) + kMs, p, v);
  EXPECT_EQ(v, 0.0) << "beyond the prediction horizon the goal stands still";
  double lo = 0, hi = 0;
  ASSERT_TRUE(sut.goal_range(0, 20 * kMs, lo, hi));
  EXPECT_EQ(lo, 1.0);
  EXPECT_EQ(hi, 1.2);
  sut.update(0, 3.0, 0, 30 * kMs, fault);
  ASSERT_TRUE(sut.goal_range(0, 30 * kMs, lo, hi));
  EXPECT_EQ(hi, 2.0) << "goals are clamped to the position limits";
  sut.reset();
  EXPECT_FALSE(sut.targeted(0));
  EXPECT_FALSE(sut.goal_range(0, 30 * kMs, lo, hi));
}

TEST(SmootherTest, TheKalmanEstimateIsBoundedByTheLimits) {
  SafetyFilterConfig cfg;
  cfg.moving_average.enabled = false;
  const std::vector<JointLimits> lim{{-1, 1, 2, 20}};
  Smoother sut(cfg, lim);
  bool fault = false, bounded = false;
  for (int k = 0; k < 30; ++k) {  // a target running away at 30 rad/s
    bounded = sut.update(0, 0.9 * k / 30.0 + (k > 10 ? 0.3 * (k - 10) : 0.0), 0, (k + 1) * 10 * kMs,
                         fault) ||
              bounded;
  }
  EXPECT_TRUE(bounded);
  EXPECT_FALSE(fault);
  EXPECT_LE(std::fabs(sut.kalman(0).state()[1]), 2.0 + 1e-9);
  EXPECT_LE(sut.kalman(0).state()[0], 1.0 + 1e-9);
}

// ---- modes ----

TEST(ModeTest, ThePriorityOrderIsEstopDisabledDeadmanRobotStartTrackingStale) {
  ModeInputs in;
  EXPECT_EQ(evaluate_mode(in), Mode::waiting_robot);
  in.has_robot_state = true;
  in.enabled = true;
  in.has_target = true;
  in.hold_after_ns = 200 * kMs;
  in.safe_after_ns = 2000 * kMs;
  EXPECT_EQ(evaluate_mode(in), Mode::following);
  in.target_age_ns = 201 * kMs;
  EXPECT_EQ(evaluate_mode(in), Mode::holding);
  in.target_age_ns = 2001 * kMs;
  EXPECT_EQ(evaluate_mode(in), Mode::safe_posture);
  in.safe_after_ns = 0;
  EXPECT_EQ(evaluate_mode(in), Mode::holding) << "safe_after_s 0 = never";
  in.target_age_ns = 0;
  in.tracking_hold = true;
  EXPECT_EQ(evaluate_mode(in), Mode::holding);
  in.starting = true;
  EXPECT_EQ(evaluate_mode(in), Mode::waiting_target);
  in.robot_state_stale = true;
  EXPECT_EQ(evaluate_mode(in), Mode::robot_stale);
  in.deadman_released = true;
  EXPECT_EQ(evaluate_mode(in), Mode::deadman);
  in.enabled = false;
  EXPECT_EQ(evaluate_mode(in), Mode::disabled);
  in.estop_latched = true;
  EXPECT_EQ(evaluate_mode(in), Mode::estop);
}

TEST(ModeTest, OneRowPerModeGivesItsNameCodeEntryCountAndReason) {
  for (size_t i = 0; i < kModeCount; ++i) {
    const auto m = static_cast<Mode>(i);
    EXPECT_EQ(mode_row(m).mode, m);
    EXPECT_STRNE(mode_name(m), "?");
    EXPECT_FALSE(mode_reason(m, ModeContext{}).empty()) << mode_name(m);
  }
  ModeContext c;
  EXPECT_EQ(mode_code(Mode::estop, c), kEstopped);
  EXPECT_EQ(mode_code(Mode::deadman, c), kDeadman);
  EXPECT_EQ(mode_code(Mode::robot_stale, c), kStale);
  EXPECT_EQ(mode_code(Mode::disabled, c), kHolding);
  EXPECT_EQ(mode_row(Mode::safe_posture).on_entry, Kind::safe_posture);
  EXPECT_FALSE(mode_row(Mode::estop).on_entry) << "the latch counts an e-stop when it engages";
  EXPECT_EQ(mode_code(Mode::following, c), kOk);
  EXPECT_EQ(mode_reason(Mode::following, c), "following");
  c.ramping = true;
  c.ramp_elapsed_s = 0.25;
  c.ramp_time_s = 1;
  EXPECT_EQ(mode_code(Mode::following, c), kLimited);
  EXPECT_EQ(mode_reason(Mode::following, c), "activation ramp 0.25/1.00 s");
  c.recent_reject = true;
  c.reject_reason = "jump";
  EXPECT_EQ(mode_code(Mode::following, c), kRejected);
  EXPECT_EQ(mode_reason(Mode::following, c), "rejected: jump");
  c.estop_source = "pendant";
  c.estop_reason = "test";
  EXPECT_EQ(mode_reason(Mode::estop, c),
            "e-stop engaged by pendant: test; holding the measured position until a reset");
  c.reset_by = "console";
  EXPECT_EQ(mode_reason(Mode::disabled, c),
            "e-stop reset by console: holding until an operator's enable");
  c.target_age_s = 0.5;
  EXPECT_EQ(mode_reason(Mode::holding, c), "no fresh joint_target for 0.50 s: holding");
}

// ---- walking ----

TEST(WalkLimiterTest, ClipsTheSpeedRampsWithinTheAccelerationAndStopsWhenStaleOrNotAllowed) {
  WalkConfig cfg;  // 0.1 m/s forward, 0.5 m/s^2, timeout 0.2 s
  WalkLimiter sut(cfg, 0.01);
  EXPECT_TRUE(sut.set_target(1.0, 0, 0, 7, 1 * kMs)) << "clipped to 0.1 m/s";
  auto o = sut.step(true, 10 * kMs);
  EXPECT_NEAR(o.forward_mps, 0.005, 1e-12) << "a_max * dt";
  EXPECT_EQ(o.source_stamp_ns, 7);
  for (int k = 2; k <= 30; ++k) {
    sut.set_target(1.0, 0, 0, 7, k * 10 * kMs - kMs);
    o = sut.step(true, k * 10 * kMs);
  }
  EXPECT_NEAR(o.forward_mps, 0.1, 1e-12);
  EXPECT_EQ(sut.step(false, 310 * kMs).forward_mps, 0.0) << "not allowed: zero at once";
  EXPECT_FALSE(sut.set_target(0.05, 0, 0, 8, 400 * kMs));
  EXPECT_GT(sut.step(true, 410 * kMs).forward_mps, 0.0);
  EXPECT_EQ(sut.step(true, 700 * kMs).forward_mps, 0.0) << "the stream went stale";
}

}  // namespace
}  // namespace mimic::safety_filter
