// The adapter's command logic and the kinematic backend: tracking, velocity and position limits
// enforced again, bad commands (NaN, wrong robot, names, sizes) ignored, lost command source,
// e-stop latching, postures, walking.
#include <gtest/gtest.h>

#include <random>

#include <cmath>
#include <limits>

#include "mimic/core/clock.hpp"
#include "mimic/robot_adapter/kinematic_backend.hpp"
#include "mimic/robot_adapter/logic.hpp"

namespace mimic::robot_adapter {
namespace {

constexpr double kDt = 0.01;
constexpr int64_t kDtNs = 10'000'000;

robot_model::RobotProfile load(const std::string& id) {
  auto p = robot_model::RobotProfile::load_by_id(id);
  if (!p) throw std::runtime_error(p.error().message);
  return *p;
}

msg::JointCommand command(const robot_model::RobotProfile& p, const std::vector<double>& q,
                          int64_t stamp = 1) {
  msg::JointCommand c;
  c.robot(p.id());
  c.names(p.joint_names());
  c.positions(q);
  c.header().source_stamp_ns(stamp);
  return c;
}

// Receipt at `now` on a simulated clock that is both the monotonic and the wall clock: the command
// was published just then (the age check passes; tests of the age check stamp their own).
void feed(AdapterLogic& logic, msg::JointCommand c, int64_t now, int64_t published = -1) {
  c.header().publish_stamp_ns(published < 0 ? now : published);
  logic.on_joint_command(c, now, now);
}

// A safety/estop message published at wall time `stamp` (the logic's start wall time is 0 here).
msg::EStop estop(bool engage, bool reset, bool enable = false, int64_t stamp = 1) {
  msg::EStop e;
  e.engage(engage);
  e.reset(reset);
  e.enable(enable);
  e.source("test");
  e.reason("unit test");
  e.header().publish_stamp_ns(stamp);
  return e;
}
msg::EStop enable_msg() { return estop(false, false, true); }

// The logic driving the kinematic backend, one 10 ms cycle at a time, on a simulated clock.
struct Rig {
  explicit Rig(const std::string& id, LogicOptions lo = {}, KinematicOptions ko = {})
      : profile(load(id)), logic(profile, lo), backend(ko) {
    backend.configure(profile);
    backend.activate(*profile.posture());
    logic.reset(backend.read_state().positions);
    logic.on_estop(enable_msg(), backend.read_state().positions);  // the operator enables motion
  }
  void cycle() {
    now += kDtNs;
    backend.write_command(logic.tick(now, kDt));
    backend.advance(kDt);
  }
  void send(const std::vector<double>& q, int64_t stamp = 1) {
    feed(logic, command(profile, q, stamp), now);
  }
  const std::vector<double>& q() const { return backend.read_state().positions; }
  robot_model::RobotProfile profile;
  AdapterLogic logic;
  KinematicBackend backend;
  int64_t now = 1'000'000'000;
};

TEST(Logic, StartsInTheNeutralPostureAndHoldsItWithoutCommands) {
  for (const char* id : {"nao_v5", "head_2dof", "bimanual"}) {
    Rig r(id);
    const auto q0 = *r.profile.posture();
    for (int i = 0; i < 100; ++i) r.cycle();
    for (size_t j = 0; j < q0.size(); ++j) EXPECT_DOUBLE_EQ(r.q()[j], q0[j]) << id << " " << j;
    EXPECT_FALSE(r.logic.source_lost()) << "no source yet is not a lost source";
    EXPECT_EQ(r.logic.applied_source_stamp_ns(), 0);
  }
}

TEST(Logic, KinematicBackendTracksCommandsOnEveryRobot) {
  for (const char* id : {"nao_v5", "head_2dof", "bimanual"}) {
    Rig r(id);
    std::vector<double> target;
    for (const auto& j : r.profile.joints()) target.push_back(j.lower_rad + 0.3 * j.range());
    for (int i = 0; i < 300; ++i) {
      r.send(target, 1000 + i);
      r.cycle();
    }
    for (size_t j = 0; j < target.size(); ++j)
      EXPECT_NEAR(r.q()[j], target[j], 1e-3) << id << " joint " << j;
    EXPECT_EQ(r.logic.applied_source_stamp_ns(), 1299);
    EXPECT_EQ(r.logic.counters().applied, 300u);
  }
}

TEST(Logic, VelocityLimitsAreEnforcedOnAStepCommand) {
  Rig r("nao_v5", {}, KinematicOptions{0.0, 1.0});  // no lag: only the limits slow it down
  std::vector<double> target;
  for (const auto& j : r.profile.joints()) target.push_back(j.upper_rad);
  auto prev_sp = r.logic.setpoint();
  auto prev_q = r.q();
  for (int i = 0; i < 200; ++i) {
    r.send(target);
    r.cycle();
    for (size_t j = 0; j < target.size(); ++j) {
      const double vmax = r.profile.joints()[j].velocity_radps;
      EXPECT_LE(std::abs(r.logic.setpoint()[j] - prev_sp[j]), vmax * kDt + 1e-12) << j;
      EXPECT_LE(std::abs(r.q()[j] - prev_q[j]), vmax * kDt + 1e-12) << j;
    }
    prev_sp = r.logic.setpoint();
    prev_q = r.q();
  }
  EXPECT_GT(r.logic.counters().velocity_clips, 0u);
}

TEST(Logic, VelocityScaleLowersTheLimit) {
  LogicOptions lo;
  lo.velocity_scale = 0.25;
  Rig r("head_2dof", lo, KinematicOptions{0.0, 1.0});
  const double vmax = 0.25 * r.profile.joints()[0].velocity_radps;
  double fastest = 0, prev = r.logic.setpoint()[0];
  for (int i = 0; i < 100; ++i) {
    r.send({1.5, 0.0});
    r.cycle();
    fastest = std::max(fastest, (r.logic.setpoint()[0] - prev) / kDt);
    prev = r.logic.setpoint()[0];
  }
  EXPECT_NEAR(fastest, vmax, 1e-9) << "cruises at the scaled limit, never faster";
}

// The last line of defence: a writer that is not the safety filter sends full-vector steps between
// far postures, reversing before the robot gets there. The setpoint (what the servos get) never
// moves faster than v_max, never changes its velocity by more than a_max dt in a cycle, never
// overshoots the range of the goals it was given, and stays inside the position limits.
TEST(Logic, RawStepsAndReversalsAreFollowedWithinVelocityAndAccelerationLimits) {
  for (const char* id : {"nao_v5", "head_2dof", "bimanual"}) {
    Rig r(id, {}, KinematicOptions{0.0, 1.0});
    const auto& joints = r.profile.joints();
    std::vector<double> low, high, lo_seen = r.logic.setpoint(), hi_seen = r.logic.setpoint();
    for (const auto& j : joints) {
      low.push_back(j.lower_rad + 0.1 * j.range());
      high.push_back(j.upper_rad - 0.1 * j.range());
    }
    std::vector<double> prev = r.logic.setpoint(), v_prev(joints.size(), 0.0);
    double worst_v = 0, worst_a = 0, worst_overshoot = 0;
    for (int i = 0; i < 600; ++i) {
      const auto& goal = (i / 23) % 2 == 0 ? high : low;  // a reversal every 0.23 s
      for (size_t j = 0; j < goal.size(); ++j) {
        lo_seen[j] = std::min(lo_seen[j], goal[j]);
        hi_seen[j] = std::max(hi_seen[j], goal[j]);
      }
      r.send(goal);
      r.cycle();
      const auto& sp = r.logic.setpoint();
      for (size_t j = 0; j < joints.size(); ++j) {
        const double v = (sp[j] - prev[j]) / kDt;
        worst_v = std::max(worst_v, std::abs(v) / joints[j].velocity_radps);
        worst_a = std::max(worst_a, std::abs(v - v_prev[j]) / kDt / joints[j].acceleration_radps2);
        worst_overshoot = std::max({worst_overshoot, sp[j] - hi_seen[j], lo_seen[j] - sp[j]});
        v_prev[j] = v;
      }
      prev = sp;
      EXPECT_TRUE(r.profile.within_limits(sp)) << id << " cycle " << i;
    }
    EXPECT_LE(worst_v, 1.0 + 1e-9) << id;
    EXPECT_LE(worst_a, 1.0 + 1e-9) << id;
    EXPECT_LE(worst_overshoot, 1e-9) << id << ": beyond the goals it was given";
    EXPECT_GT(r.logic.counters().acceleration_clips, 0u) << id;
    EXPECT_GT(r.logic.counters().velocity_clips, 0u) << id;
  }
}

// Commands that carry velocities (the safety filter's) are followed with them as the goal's
// velocity: a smooth trajectory within the limits passes through unchanged, not one step behind.
TEST(Logic, ASmoothCommandWithVelocitiesPassesThroughUnchanged) {
  Rig r("head_2dof", {}, KinematicOptions{0.0, 1.0});
  double worst = 0;
  for (int i = 1; i <= 300; ++i) {  // from rest: 0.25 (1 - cos 2t), up to 0.5 rad/s and 1 rad/s^2
    const double t = i * kDt;
    auto c = command(r.profile, {0.25 * (1.0 - std::cos(2.0 * t)), 0.0});
    c.velocities({0.5 * std::sin(2.0 * t), 0.0});
    feed(r.logic, c, r.now);
    r.cycle();
    worst = std::max(worst, std::abs(r.logic.setpoint()[0] - c.positions()[0]));
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_EQ(r.logic.counters().acceleration_clips, 0u);
  EXPECT_EQ(r.logic.counters().velocity_clips, 0u);
}

// A blocked (or far lagging) joint: the setpoint brakes once it is tracking_window_rad ahead of
// the measured position instead of winding up a lurch for when the joint comes free.
TEST(Logic, TheSetpointBrakesInsteadOfRunningAheadOfABlockedJoint) {
  auto profile = load("nao_v5");
  LogicOptions lo;
  lo.startup_hold_s = 0;
  lo.tracking_window_rad = 0.2;
  AdapterLogic logic(profile, lo);
  const int64_t t0 = 1'000'000'000;
  const auto q0 = *profile.posture();
  logic.reset(q0, t0);
  logic.on_estop(enable_msg(), q0);
  const size_t yaw = *profile.index("HeadYaw");
  const auto& j = profile.joints()[yaw];
  auto goal = q0;
  goal[yaw] = 1.5;
  const auto blocked = q0;  // the robot does not move
  double furthest = 0;
  for (int i = 1; i <= 200; ++i) {
    feed(logic, command(profile, goal), t0 + i * kDtNs);
    logic.tick(t0 + i * kDtNs, kDt, blocked);
    furthest = std::max(furthest, logic.setpoint()[yaw] - q0[yaw]);
  }
  const double bound = 0.2 + j.velocity_radps * kDt +
                       j.velocity_radps * j.velocity_radps / (2 * j.acceleration_radps2);
  ASSERT_LT(bound, goal[yaw] - q0[yaw]) << "the test needs a goal beyond window + braking distance";
  EXPECT_GT(furthest, 0.2);
  EXPECT_LE(furthest, bound + 1e-9) << "window + one step + braking distance";
  EXPECT_GT(logic.counters().tracking_clips, 0u);
  // the joint comes free (follows the setpoint): the setpoint goes on to the goal
  for (int i = 201; i <= 600; ++i) {
    feed(logic, command(profile, goal), t0 + i * kDtNs);
    const auto measured = logic.setpoint();
    logic.tick(t0 + i * kDtNs, kDt, measured);
  }
  EXPECT_NEAR(logic.setpoint()[yaw], 1.5, 1e-6);
}

TEST(Logic, PositionsOutsideTheLimitsAreClippedAndCounted) {
  Rig r("head_2dof");
  const auto& yaw = r.profile.joints()[0];
  const auto& pitch = r.profile.joints()[1];
  for (int i = 0; i < 200; ++i) {
    r.send({yaw.upper_rad + 1.0, pitch.lower_rad - 5.0});
    r.cycle();
  }
  EXPECT_DOUBLE_EQ(r.logic.goal()[0], yaw.upper_rad);
  EXPECT_DOUBLE_EQ(r.logic.goal()[1], pitch.lower_rad);
  EXPECT_NEAR(r.q()[0], yaw.upper_rad, 1e-6);
  EXPECT_NEAR(r.q()[1], pitch.lower_rad, 1e-6);
  EXPECT_TRUE(r.profile.within_limits(r.q()));
  EXPECT_EQ(r.logic.counters().position_clips, 200u);
}

TEST(Logic, NonFiniteCommandsAreIgnoredAndTheRobotHolds) {
  Rig r("nao_v5");
  auto target = *r.profile.posture();
  target[0] = 0.5;
  for (int i = 0; i < 100; ++i) {
    r.send(target, 7);
    r.cycle();
  }
  const auto held = r.q();
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    auto t = target;
    t[0] = -0.5;
    t[5] = bad;
    for (int i = 0; i < 20; ++i) {
      r.send(t, 8);
      r.cycle();
    }
  }
  auto with_v = command(r.profile, target, 9);  // finite positions, a NaN velocity
  with_v.positions()[0] = -0.5;
  with_v.velocities(std::vector<double>(target.size(), 0.0));
  with_v.velocities()[3] = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 20; ++i) {
    feed(r.logic, with_v, r.now);
    r.cycle();
  }
  for (size_t j = 0; j < held.size(); ++j) EXPECT_NEAR(r.q()[j], held[j], 1e-9) << j;
  EXPECT_EQ(r.logic.counters().rejected_nonfinite, 80u);
  EXPECT_EQ(r.logic.applied_source_stamp_ns(), 7)
      << "the stamp is that of the last applied command";
  for (double x : r.logic.setpoint()) EXPECT_TRUE(std::isfinite(x));
}

// Late commands are dropped, not executed: a command published more than max_command_age_s before
// its receipt (a stall upstream or in the network), one stamped in the future by as much (clocks
// apart), and one without a publish stamp are refused and counted; only accepted commands keep the
// source alive, so a stream of late ones ends in the lost-source hold.
TEST(Logic, LateCommandsAreRefusedCountedAndEndInTheLostSourceHold) {
  Rig r("head_2dof");
  for (int i = 0; i < 50; ++i) {
    r.send({0.3, 0.0});
    r.cycle();
  }
  ASSERT_EQ(r.logic.counters().applied, 50u);
  const auto moving_to = r.logic.goal();
  const int64_t age = 150'000'000;  // > max_command_age_s (0.1 s)
  for (int i = 0; i < 40; ++i) {
    const int64_t published = i % 3 == 0 ? r.now - age : (i % 3 == 1 ? r.now + age : 0);
    feed(r.logic, command(r.profile, {-0.5, 0.2}), r.now, published);
    r.cycle();
  }
  EXPECT_EQ(r.logic.counters().rejected_late, 40u);
  EXPECT_EQ(r.logic.counters().applied, 50u);
  EXPECT_NE(r.logic.goal()[0], -0.5) << "a late command became the goal";
  EXPECT_TRUE(r.logic.source_lost()) << "only late commands for 0.4 s: the source is lost";
  EXPECT_NEAR(r.logic.goal()[0], moving_to[0], 0.1);
  // 99 ms old is still accepted
  feed(r.logic, command(r.profile, {-0.5, 0.2}), r.now, r.now - 99'000'000);
  EXPECT_EQ(r.logic.counters().applied, 51u);
  EXPECT_DOUBLE_EQ(r.logic.goal()[0], -0.5);
  // max_command_age_s 0: no age check
  LogicOptions off;
  off.max_command_age_s = 0;
  Rig any("head_2dof", off);
  any.now += 2'000'000'000;  // past the startup hold
  feed(any.logic, command(any.profile, {0.1, 0.0}), any.now, 1);
  EXPECT_EQ(any.logic.counters().applied, 1u);
}

TEST(Logic, CommandsForAnotherRobotOrWithWrongNamesOrSizesAreRejected) {
  Rig r("nao_v5");
  const auto q0 = *r.profile.posture();
  auto c = command(r.profile, q0);
  c.robot("bimanual");
  feed(r.logic, c, r.now);
  c = command(r.profile, q0);
  c.names()[3] = "NoSuchJoint";
  feed(r.logic, c, r.now);
  c = command(r.profile, q0);
  c.names().pop_back();
  feed(r.logic, c, r.now);
  c = command(r.profile, q0);
  c.names()[1] = c.names()[0];  // duplicate
  feed(r.logic, c, r.now);
  c = command(r.profile, q0);
  c.positions().pop_back();
  feed(r.logic, c, r.now);
  c = command(r.profile, q0);
  c.velocities({1.0, 2.0});
  feed(r.logic, c, r.now);
  const auto& k = r.logic.counters();
  EXPECT_EQ(k.rejected_robot, 1u);
  EXPECT_EQ(k.rejected_names, 3u);
  EXPECT_EQ(k.rejected_size, 2u);
  EXPECT_EQ(k.applied, 0u);
  EXPECT_FALSE(r.logic.source_active(r.now)) << "rejected commands do not make a command source";
}

TEST(Logic, JointNamesInAnotherOrderAreMappedByName) {
  Rig r("head_2dof");
  msg::JointCommand c;
  c.robot("head_2dof");
  c.names({"HeadPitch", "HeadYaw"});
  c.positions({0.1, -0.2});
  for (int i = 0; i < 100; ++i) {
    feed(r.logic, c, r.now);
    r.cycle();
  }
  EXPECT_NEAR(r.q()[0], -0.2, 1e-3);  // HeadYaw
  EXPECT_NEAR(r.q()[1], 0.1, 1e-3);   // HeadPitch
}

TEST(Logic, LostCommandSourceHoldsThenRecoversWithoutAJump) {
  Rig r("head_2dof", {}, KinematicOptions{0.0, 1.0});
  double t = 0;
  for (int i = 0; i < 100; ++i, t += kDt) {  // a moving command
    r.send({0.4 * std::sin(2.0 * t), 0.0});
    r.cycle();
  }
  EXPECT_TRUE(r.logic.source_active(r.now));
  const auto before = r.q();
  // commands stop: 0.2 s later the source is lost and the robot holds
  for (int i = 0; i < 19; ++i) r.cycle();
  EXPECT_FALSE(r.logic.source_lost());
  for (int i = 0; i < 3; ++i) r.cycle();
  EXPECT_TRUE(r.logic.source_lost());
  EXPECT_EQ(r.logic.counters().source_lost, 1u);
  EXPECT_EQ(r.logic.goal_kind(), Goal::hold);
  for (int i = 0; i < 100; ++i) r.cycle();
  const auto held = r.q();
  for (int i = 0; i < 100; ++i) r.cycle();
  EXPECT_NEAR(r.q()[0], held[0], 1e-12) << "holds still";
  EXPECT_NEAR(held[0], before[0], 0.1)
      << "where the last command left it (plus its braking distance)";
  // commands return far away: followed again at no more than v_max
  const double vmax = r.profile.joints()[0].velocity_radps;
  auto prev = r.q();
  for (int i = 0; i < 100; ++i) {
    r.send({-0.5, 0.2});
    r.cycle();
    EXPECT_LE(std::abs(r.q()[0] - prev[0]), vmax * kDt + 1e-12);
    prev = r.q();
  }
  EXPECT_FALSE(r.logic.source_lost());
  EXPECT_NEAR(r.q()[0], -0.5, 1e-9);
}

TEST(Logic, EStopLatchesHoldsTheMeasuredPositionAndIgnoresCommandsUntilReset) {
  Rig r("head_2dof");
  for (int i = 0; i < 10; ++i) {  // moving toward 0.5
    r.send({0.5, 0.0});
    r.cycle();
  }
  r.logic.on_estop(estop(true, false), r.q());
  const auto held = r.q();
  EXPECT_TRUE(r.logic.estopped());
  msg::WalkCommand w;
  w.robot("head_2dof");
  w.forward_mps(0.2);
  for (int i = 0; i < 200; ++i) {
    r.send({-0.5, 0.2});
    r.logic.on_walk_command(w, r.now);
    r.cycle();
    EXPECT_NEAR(r.q()[0], held[0], 1e-12);
    EXPECT_TRUE(r.logic.tick(r.now, 0).base.zero());
  }
  EXPECT_EQ(r.logic.counters().ignored_estop, 200u);
  // an engage + reset in one message stays engaged; a second engage changes nothing
  r.logic.on_estop(estop(true, true), r.q());
  EXPECT_TRUE(r.logic.estopped());
  // posture refused while e-stopped
  msg::PostureRequest p;
  p.robot("head_2dof");
  p.posture("center");
  r.logic.on_posture_request(p, r.now + 10 * 1'000'000'000LL);
  EXPECT_EQ(r.logic.counters().postures_refused, 1u);
  EXPECT_EQ(r.logic.on_estop(enable_msg(), r.q()), EStopLatch::Change::enable_refused)
      << "no enable while latched";
  // reset: does not restart (ISO 13850): commands stay ignored until an enable, then are followed
  EXPECT_EQ(r.logic.on_estop(estop(false, true), r.q()), EStopLatch::Change::reset);
  EXPECT_FALSE(r.logic.estopped());
  EXPECT_FALSE(r.logic.enabled());
  for (int i = 0; i < 50; ++i) {
    r.send({-0.5, 0.2});
    r.cycle();
  }
  EXPECT_NEAR(r.q()[0], held[0], 1e-12);
  EXPECT_EQ(r.logic.counters().ignored_disabled, 50u);
  r.logic.on_posture_request(p, r.now + 10 * 1'000'000'000LL);
  EXPECT_EQ(r.logic.counters().postures_refused, 2u) << "no posture before an enable either";
  EXPECT_EQ(r.logic.on_estop(enable_msg(), r.q()), EStopLatch::Change::enabled);
  for (int i = 0; i < 200; ++i) {
    r.send({-0.5, 0.2});
    r.cycle();
  }
  EXPECT_NEAR(r.q()[0], -0.5, 1e-3);
}

TEST(Logic, StartsDisabledAndOnlyAnEnablePublishedAfterTheStartArmsIt) {
  auto profile = load("head_2dof");
  AdapterLogic logic(profile, LogicOptions{});
  const int64_t t0 = 5'000'000'000, start_wall = 1'000'000'000'000;
  logic.reset({0.0, 0.0}, t0, start_wall);
  const int64_t t = t0 + 2'000'000'000;  // after the start-up hold
  feed(logic, command(profile, {0.3, 0.0}), t);
  EXPECT_EQ(logic.counters().ignored_disabled, 1u)
      << "no motion at start without an operator's enable";
  logic.tick(t + 10'000'000, kDt);
  EXPECT_DOUBLE_EQ(logic.setpoint()[0], 0.0);
  // the history a restarted process is handed (published before it started) arms nothing
  EXPECT_EQ(logic.on_estop(estop(false, true, true, start_wall - 1), {0.0, 0.0}),
            EStopLatch::Change::history_ignored);
  EXPECT_EQ(logic.on_estop(estop(false, false, true, 0), {0.0, 0.0}),
            EStopLatch::Change::history_ignored)
      << "an unstamped enable has no age: refused";
  EXPECT_FALSE(logic.enabled());
  // ... but an engage from the history is obeyed
  EXPECT_EQ(logic.on_estop(estop(true, false, false, start_wall - 1), {0.0, 0.0}),
            EStopLatch::Change::engaged);
  EXPECT_EQ(logic.on_estop(estop(false, true, false, start_wall + 1), {0.0, 0.0}),
            EStopLatch::Change::reset);
  EXPECT_EQ(logic.on_estop(estop(false, false, true, start_wall + 2), {0.0, 0.0}),
            EStopLatch::Change::enabled);
  feed(logic, command(profile, {0.3, 0.0}), t + 20'000'000);
  EXPECT_EQ(logic.counters().applied, 1u);
}

TEST(Logic, ALatchRestoredAtStartHoldsUntilResetAndEnable) {
  auto profile = load("head_2dof");
  AdapterLogic logic(profile, LogicOptions{});
  const int64_t t0 = 5'000'000'000;
  logic.reset({0.0, 0.0}, t0, 100);
  logic.restore_estop(true, "gamepad_gateway", "Home pressed");
  EXPECT_TRUE(logic.estopped());
  EXPECT_NE(logic.estop_reason().find("gamepad_gateway"), std::string::npos);
  EXPECT_EQ(logic.on_estop(estop(false, false, true, 200), {0.0, 0.0}),
            EStopLatch::Change::enable_refused);
  feed(logic, command(profile, {0.3, 0.0}), t0 + 2'000'000'000);
  EXPECT_EQ(logic.counters().ignored_estop, 1u);
  EXPECT_EQ(logic.on_estop(estop(false, true, true, 300), {0.0, 0.0}), EStopLatch::Change::enabled)
      << "one message may reset and enable";
  feed(logic, command(profile, {0.3, 0.0}), t0 + 2'100'000'000);
  EXPECT_EQ(logic.counters().applied, 1u);
}

TEST(Logic, CommandsAreIgnoredForTheStartupHoldSoALatchedEStopComesFirst) {
  auto profile = load("head_2dof");
  LogicOptions lo;
  lo.startup_hold_s = 0.5;
  AdapterLogic logic(profile, lo);
  const int64_t t0 = 5'000'000'000;
  logic.reset({0.0, 0.0}, t0);
  logic.on_estop(enable_msg(), {0.0, 0.0});
  feed(logic, command(profile, {0.3, 0.0}), t0 + 100'000'000);
  EXPECT_EQ(logic.counters().ignored_startup, 1u);
  EXPECT_FALSE(logic.source_active(t0 + 100'000'000));
  logic.tick(t0 + 110'000'000, kDt);
  EXPECT_DOUBLE_EQ(logic.setpoint()[0], 0.0);
  feed(logic, command(profile, {0.3, 0.0}), t0 + 500'000'000);
  EXPECT_EQ(logic.counters().applied, 1u);
}

TEST(Logic, TheEStopCycleTellsTheBackendToStopWhereTheRobotIs) {
  Rig r("head_2dof");
  r.send({0.5, 0.0});
  r.cycle();
  EXPECT_FALSE(r.logic.tick(r.now, kDt).hold);
  r.logic.on_estop(estop(true, false), {0.004, 0.0});
  const auto& c = r.logic.tick(r.now + kDtNs, kDt);
  EXPECT_TRUE(c.hold);
  EXPECT_DOUBLE_EQ(c.positions[0], 0.004);
  EXPECT_FALSE(r.logic.tick(r.now + 2 * kDtNs, kDt).hold) << "only the one cycle";
}

TEST(Logic, PostureIsHonouredOnlyWithoutAnActiveCommandSource) {
  Rig r("nao_v5", {}, KinematicOptions{0.0, 1.0});
  msg::PostureRequest p;
  p.robot("nao_v5");
  p.posture("crouch");
  p.blend_time_s(1.0);
  r.logic.on_posture_request(p, r.now);  // idle: honoured
  EXPECT_EQ(r.logic.counters().postures, 1u);
  const auto crouch = *r.profile.posture("crouch");
  for (int i = 0; i < 50; ++i) r.cycle();
  // half way through a 1 s blend: every joint about half way (unless limited by v_max)
  const auto stand = *r.profile.posture("stand");
  const size_t knee = *r.profile.index("LKneePitch");
  EXPECT_NEAR(r.q()[knee], 0.5 * (stand[knee] + crouch[knee]), 0.05);
  for (int i = 0; i < 200; ++i) r.cycle();
  for (size_t j = 0; j < crouch.size(); ++j) EXPECT_NEAR(r.q()[j], crouch[j], 1e-6) << j;
  // with commands flowing a posture is refused
  r.send(stand);
  r.cycle();
  p.posture("sit");
  r.logic.on_posture_request(p, r.now);
  EXPECT_EQ(r.logic.counters().postures_refused, 1u);
  // unknown posture / other robot: rejected
  p.posture("handstand");
  r.logic.on_posture_request(p, r.now);
  p.robot("bimanual");
  p.posture("ready");
  r.logic.on_posture_request(p, r.now);
  EXPECT_EQ(r.logic.counters().postures_rejected, 2u);
}

TEST(Logic, WalkIsClippedZeroedWhenStaleAndIntegratedIntoTheBase) {
  Rig r("nao_v5");
  msg::WalkCommand w;
  w.robot("nao_v5");
  w.forward_mps(5.0);  // clipped to 0.3
  for (int i = 0; i < 100; ++i) {
    r.logic.on_walk_command(w, r.now);
    r.cycle();
  }
  EXPECT_NEAR(r.backend.read_state().base.x, 0.3, 1e-6);
  EXPECT_EQ(r.logic.counters().walk_clips, 100u);
  for (int i = 0; i < 100; ++i) r.cycle();  // stops after walk timeout 0.2 s
  EXPECT_NEAR(r.backend.read_state().base.x, 0.3 + 0.3 * 0.2, 0.004);
  EXPECT_EQ(r.logic.counters().walk_timeouts, 1u);
  w.forward_mps(std::numeric_limits<double>::quiet_NaN());
  r.logic.on_walk_command(w, r.now);
  w.forward_mps(0.1);
  w.robot("head_2dof");
  r.logic.on_walk_command(w, r.now);
  EXPECT_EQ(r.logic.counters().walk_rejected, 2u);
}

TEST(Base, IntegrationFollowsStraightLinesAndArcs) {
  BasePose p;
  for (int i = 0; i < 100; ++i) integrate_base(p, {0.1, 0.0, 0.0}, 0.01);
  EXPECT_NEAR(p.x, 0.1, 1e-12);
  p = {};
  for (int i = 0; i < 100; ++i) integrate_base(p, {0.0, 0.1, 0.0}, 0.01);
  EXPECT_NEAR(p.y, 0.1, 1e-12);
  p = {};
  // a half circle of radius 1: forward pi m at pi rad/s for 1 s ends at (0, 2), heading pi
  for (int i = 0; i < 1000; ++i) integrate_base(p, {M_PI, 0.0, M_PI}, 0.001);
  EXPECT_NEAR(p.x, 0.0, 1e-5);
  EXPECT_NEAR(p.y, 2.0, 1e-5);
  EXPECT_NEAR(std::abs(p.yaw), M_PI, 1e-9);
}

TEST(KinematicBackend, RefusesBadInput) {
  auto profile = load("head_2dof");
  KinematicBackend b;
  b.configure(profile);
  EXPECT_THROW(b.activate({0.0}), std::invalid_argument);
  b.activate({0.0, 0.0});
  BackendCommand c;
  c.positions = {0.0};
  EXPECT_THROW(b.write_command(c), std::invalid_argument);
  c.positions = {std::numeric_limits<double>::quiet_NaN(), 0.0};
  EXPECT_THROW(b.write_command(c), std::invalid_argument);
  b.advance(0.01);
  EXPECT_DOUBLE_EQ(b.read_state().positions[0], 0.0);
}

TEST(KinematicBackend, FirstOrderLagWithTheConfiguredTimeConstant) {
  auto profile = load("bimanual");
  KinematicBackend b(KinematicOptions{0.1, 1.0, false});  // the pure lag
  b.configure(profile);
  auto q0 = *profile.posture();
  b.activate(q0);
  BackendCommand c;
  c.positions = q0;
  const size_t j = *profile.index("LeftShoulderYaw");
  c.positions[j] =
      q0[j] + 0.1;  // small step: never velocity-limited (2 rad/s * 0.01 s > 0.1 / 0.1 * 0.01)
  b.write_command(c);
  for (int i = 0; i < 10; ++i) b.advance(0.01);  // one time constant
  // the setpoint ramps to its new value over the first cycle (h), then stays: the lag's exact
  // response at t = tau is 0.1 (1 - (tau / h) (e^(-(tau - h) / tau) - e^(-1)))
  const double tau = 0.1, h = 0.01;
  EXPECT_NEAR(b.read_state().positions[j] - q0[j],
              0.1 * (1.0 - tau / h * (std::exp(-(tau - h) / tau) - std::exp(-1.0))), 1e-12);
}

// The trajectory does not depend on how time is cut into cycles: a late cycle and the early one
// after it end where two regular cycles do (so finite differences over the cycles' stamps see the
// motion the robot made, not the scheduling).
TEST(KinematicBackend, TheMotionDoesNotDependOnHowTimeIsCutIntoCycles) {
  auto profile = load("head_2dof");
  const auto q0 = *profile.posture();
  auto run = [&](const std::vector<double>& cuts) {
    KinematicBackend b(KinematicOptions{0.02, 1.0, false});  // the pure lag
    b.configure(profile);
    b.activate(q0);
    BackendCommand c;
    double t = 0;
    for (double dt : cuts) {
      t += dt;
      c.positions = q0;
      c.positions[0] = q0[0] + 2.0 * t;  // a 2 rad/s ramp
      b.write_command(c);
      b.advance(dt);
    }
    return b.read_state().positions[0];
  };
  const double regular = run({0.01, 0.01, 0.01, 0.01});
  EXPECT_NEAR(run({0.01, 0.018, 0.002, 0.01}), regular, 1e-12);
  EXPECT_NEAR(run({0.004, 0.016, 0.015, 0.005}), regular, 1e-12);
  EXPECT_GT(regular - q0[0], 0.03);
}

// A setpoint within the acceleration limit on its own cycles (as AdapterLogic makes it: the
// velocity of consecutive steps changes by at most a (dt_prev + dt) / 2), with irregular cycles and
// reversals: the lag alone leaves the limit by up to ~1.3x over consecutive cycles (what `mimic
// monitor` saw as single-instant state-acceleration excesses), the backend's state does not.
TEST(KinematicBackend, TheStateStaysWithinTheAccelerationLimitOnIrregularCycles) {
  auto profile = load("head_2dof");
  const auto q0 = *profile.posture();
  const auto& joint = profile.joints()[0];
  const double a = joint.acceleration_radps2;
  ASSERT_GT(a, 0);
  std::mt19937 rng(3);
  const std::vector<double> cut{0.01, 0.01, 0.009, 0.011, 0.004, 0.016, 0.03, 0.002};
  // the worst ratio (velocity change between consecutive cycles) / (a (dt_prev + dt) / 2)
  auto worst = [&](bool limit) {
    double w = 0;
    for (int trial = 0; trial < 300; ++trial) {
      KinematicBackend b(KinematicOptions{0.02, 1.0, limit});
      b.configure(profile);
      b.activate(q0);
      BackendCommand c;
      c.positions = q0;
      double v = 0, dt_prev = 0.01, q_prev = q0[0], vs_prev = 0;
      int sign = 1;
      for (int k = 0; k < 80; ++k) {
        const double dt = cut[rng() % cut.size()];
        // toward the middle of the range (never into a position limit), with random reversals
        sign = c.positions[0] > 0.5 * (joint.lower_rad + joint.upper_rad) ? -1 : 1;
        if (rng() % 4 == 0) sign = -sign;
        v = std::clamp(v + sign * a * 0.5 * (dt_prev + dt), -0.2 * joint.velocity_radps,
                       0.2 * joint.velocity_radps);
        c.positions[0] += v * dt;
        b.write_command(c);
        b.advance(dt);
        const double q = b.read_state().positions[0];
        const double vs = (q - q_prev) / dt;
        if (k > 0) w = std::max(w, std::abs(vs - vs_prev) / (a * 0.5 * (dt_prev + dt)));
        q_prev = q;
        vs_prev = vs;
        dt_prev = dt;
      }
    }
    return w;
  };
  EXPECT_GT(worst(false), 1.05) << "the case this test is about: the lag alone exceeds the limit";
  EXPECT_LE(worst(true), 1.0 + 1e-9);
}

}  // namespace
}  // namespace mimic::robot_adapter
