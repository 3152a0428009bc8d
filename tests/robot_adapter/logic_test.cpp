// The adapter's command logic and the kinematic backend: tracking, velocity and position limits
// enforced again, bad commands (NaN, wrong robot, names, sizes) ignored, lost command source,
// e-stop latching, postures, walking.
#include <gtest/gtest.h>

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

msg::JointCommand command(const robot_model::RobotProfile& p, const std::vector<double>& q, int64_t stamp = 1) {
  msg::JointCommand c;
  c.robot(p.id());
  c.names(p.joint_names());
  c.positions(q);
  c.header().source_stamp_ns(stamp);
  return c;
}

msg::EStop estop(bool engage, bool reset) {
  msg::EStop e;
  e.engage(engage);
  e.reset(reset);
  e.source("test");
  e.reason("unit test");
  return e;
}

// The logic driving the kinematic backend, one 10 ms cycle at a time, on a simulated clock.
struct Rig {
  explicit Rig(const std::string& id, LogicOptions lo = {}, KinematicOptions ko = {})
      : profile(load(id)), logic(profile, lo), backend(ko) {
    backend.configure(profile);
    backend.activate(*profile.posture());
    logic.reset(backend.read_state().positions);
  }
  void cycle() {
    now += kDtNs;
    backend.write_command(logic.tick(now, kDt));
    backend.advance(kDt);
  }
  void send(const std::vector<double>& q, int64_t stamp = 1) { logic.on_joint_command(command(profile, q, stamp), now); }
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
    for (size_t j = 0; j < target.size(); ++j) EXPECT_NEAR(r.q()[j], target[j], 1e-3) << id << " joint " << j;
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
  r.send({0.5, 0.0});
  r.cycle();
  EXPECT_NEAR(r.logic.setpoint()[0], vmax * kDt, 1e-12);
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
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    auto t = target;
    t[0] = -0.5;
    t[5] = bad;
    for (int i = 0; i < 20; ++i) {
      r.send(t, 8);
      r.cycle();
    }
  }
  for (size_t j = 0; j < held.size(); ++j) EXPECT_NEAR(r.q()[j], held[j], 1e-9) << j;
  EXPECT_EQ(r.logic.counters().rejected_nonfinite, 60u);
  EXPECT_EQ(r.logic.applied_source_stamp_ns(), 7) << "the stamp is that of the last applied command";
  for (double x : r.logic.setpoint()) EXPECT_TRUE(std::isfinite(x));
}

TEST(Logic, CommandsForAnotherRobotOrWithWrongNamesOrSizesAreRejected) {
  Rig r("nao_v5");
  const auto q0 = *r.profile.posture();
  auto c = command(r.profile, q0);
  c.robot("bimanual");
  r.logic.on_joint_command(c, r.now);
  c = command(r.profile, q0);
  c.names()[3] = "NoSuchJoint";
  r.logic.on_joint_command(c, r.now);
  c = command(r.profile, q0);
  c.names().pop_back();
  r.logic.on_joint_command(c, r.now);
  c = command(r.profile, q0);
  c.names()[1] = c.names()[0];  // duplicate
  r.logic.on_joint_command(c, r.now);
  c = command(r.profile, q0);
  c.positions().pop_back();
  r.logic.on_joint_command(c, r.now);
  c = command(r.profile, q0);
  c.velocities({1.0, 2.0});
  r.logic.on_joint_command(c, r.now);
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
    r.logic.on_joint_command(c, r.now);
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
  const auto held = r.q();
  for (int i = 0; i < 100; ++i) r.cycle();
  EXPECT_NEAR(r.q()[0], held[0], 1e-12);
  EXPECT_NEAR(held[0], before[0], 1e-9) << "holds the last setpoint";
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
  // reset: holds until a command arrives, then follows
  r.logic.on_estop(estop(false, true), r.q());
  EXPECT_FALSE(r.logic.estopped());
  for (int i = 0; i < 10; ++i) r.cycle();
  EXPECT_NEAR(r.q()[0], held[0], 1e-12);
  for (int i = 0; i < 200; ++i) {
    r.send({-0.5, 0.2});
    r.cycle();
  }
  EXPECT_NEAR(r.q()[0], -0.5, 1e-3);
}

TEST(Logic, CommandsAreIgnoredForTheStartupHoldSoALatchedEStopComesFirst) {
  auto profile = load("head_2dof");
  LogicOptions lo;
  lo.startup_hold_s = 0.5;
  AdapterLogic logic(profile, lo);
  const int64_t t0 = 5'000'000'000;
  logic.reset({0.0, 0.0}, t0);
  logic.on_joint_command(command(profile, {0.3, 0.0}), t0 + 100'000'000);
  EXPECT_EQ(logic.counters().ignored_startup, 1u);
  EXPECT_FALSE(logic.source_active(t0 + 100'000'000));
  logic.tick(t0 + 110'000'000, kDt);
  EXPECT_DOUBLE_EQ(logic.setpoint()[0], 0.0);
  logic.on_joint_command(command(profile, {0.3, 0.0}), t0 + 500'000'000);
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
  KinematicBackend b(KinematicOptions{0.1, 1.0});
  b.configure(profile);
  auto q0 = *profile.posture();
  b.activate(q0);
  BackendCommand c;
  c.positions = q0;
  const size_t j = *profile.index("LeftShoulderYaw");
  c.positions[j] = q0[j] + 0.1;  // small step: never velocity-limited (2 rad/s * 0.01 s > 0.1 / 0.1 * 0.01)
  b.write_command(c);
  for (int i = 0; i < 10; ++i) b.advance(0.01);  // one time constant
  EXPECT_NEAR(b.read_state().positions[j] - q0[j], 0.1 * (1.0 - std::exp(-1.0)), 1e-9);
}

}  // namespace
}  // namespace mimic::robot_adapter
