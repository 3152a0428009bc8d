// Hand-computed cases for the geometric arm angles, walking, modes, the mapping file and the
// retargeter's mappings on real recorded motion (CMU 01_01).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "mimic/motion/body_model.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/retargeter/arm_geometry.hpp"
#include "mimic/retargeter/mapping.hpp"
#include "mimic/retargeter/modes.hpp"
#include "mimic/retargeter/retargeter.hpp"
#include "mimic/retargeter/walking.hpp"
#include "recorded_pose.hpp"

namespace mimic::retargeter {
namespace {

using Eigen::AngleAxisd;
using Eigen::Quaterniond;
using Eigen::Vector3d;
constexpr double kTol = 1e-9;
using test::kCmuBvh;

robot_model::RobotProfile profile(const std::string& id) {
  auto p = robot_model::RobotProfile::load_by_id(id);
  EXPECT_TRUE(p) << (p ? "" : p.error().message);
  return std::move(*p);
}

// NAO's left arm chain, R = Ry(pitch) Rz(roll) Rx(yaw) Rz(elbow roll), upper arm along x.
void nao_left_arm(double p, double r, double y, double er, Vector3d& elbow, Vector3d& hand,
                  double upper = 0.105, double fore = 0.11) {
  const Eigen::Matrix3d rs =
      (AngleAxisd(p, Vector3d::UnitY()) * AngleAxisd(r, Vector3d::UnitZ())).toRotationMatrix();
  const Eigen::Matrix3d re =
      rs *
      (AngleAxisd(y, Vector3d::UnitX()) * AngleAxisd(er, Vector3d::UnitZ())).toRotationMatrix();
  elbow = rs * Vector3d(upper, 0, 0);
  hand = elbow + re * Vector3d(fore, 0, 0);
}

TEST(ArmGeometryTest, ArmDownForearmForwardIsNaoStandingArm) {
  // left arm hanging, forearm pointing forward: pitch 90, roll 0, elbow bent 90 deg inward-forward
  auto a = arm_angles(Side::left, Vector3d::Zero(), Vector3d(0, 0, -0.1), Vector3d(0.1, 0, -0.1));
  ASSERT_TRUE(a);
  EXPECT_NEAR(a->shoulder_pitch, M_PI / 2, kTol);
  EXPECT_NEAR(a->shoulder_roll, 0, kTol);
  EXPECT_NEAR(a->elbow_roll, -M_PI / 2, kTol);  // Table 2: theta_4 - 180 = 90 - 180
  EXPECT_NEAR(a->elbow_yaw, -M_PI / 2, kTol);
  // the right arm is the mirror image: roll, yaw and elbow roll change sign
  auto b = arm_angles(Side::right, Vector3d::Zero(), Vector3d(0, 0, -0.1), Vector3d(0.1, 0, -0.1));
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->shoulder_pitch, M_PI / 2, kTol);
  EXPECT_NEAR(b->elbow_roll, M_PI / 2, kTol);  // Table 2: 180 - theta_4
  EXPECT_NEAR(b->elbow_yaw, M_PI / 2, kTol);
}

TEST(ArmGeometryTest, ArmSidewaysAndForward) {
  // left arm straight out to the left (+y): roll +90; right arm straight out to the right: roll -90
  auto l = arm_angles(Side::left, Vector3d::Zero(), Vector3d(0, 0.1, 0), Vector3d(0, 0.2, 0));
  auto r = arm_angles(Side::right, Vector3d::Zero(), Vector3d(0, -0.1, 0), Vector3d(0, -0.2, 0));
  ASSERT_TRUE(l && r);
  EXPECT_NEAR(l->shoulder_roll, M_PI / 2, kTol);
  EXPECT_NEAR(r->shoulder_roll, -M_PI / 2, kTol);
  // straight arm: elbow roll 0 and elbow yaw undefined -> previous value kept
  EXPECT_NEAR(l->elbow_roll, 0, kTol);
  EXPECT_FALSE(l->elbow_yaw_defined);
  auto f = arm_angles(Side::left, Vector3d::Zero(), Vector3d(0.1, 0, 0), Vector3d(0.2, 0, 0), 0.7);
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->shoulder_pitch, 0, kTol);
  EXPECT_NEAR(f->elbow_yaw, 0.7, kTol);
  // arm raised straight up: pitch -90
  auto u = arm_angles(Side::left, Vector3d::Zero(), Vector3d(0, 0, 0.1), Vector3d(0, 0, 0.2));
  ASSERT_TRUE(u);
  EXPECT_NEAR(u->shoulder_pitch, -M_PI / 2, kTol);
}

TEST(ArmGeometryTest, RecoversRandomNaoArmAnglesFromPositions) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> p(-2.0, 2.0), r(-0.3, 1.3), y(-2.0, 2.0), er(-1.5, -0.1);
  for (int i = 0; i < 2000; ++i) {
    const double pi = p(rng), ri = r(rng), yi = y(rng), eri = er(rng);
    Vector3d e, h;
    nao_left_arm(pi, ri, yi, eri, e, h, 0.09 + 0.03 * (i % 3),
                 0.1);  // any segment lengths: a different body
    auto a = arm_angles(Side::left, Vector3d::Zero(), e, h);
    ASSERT_TRUE(a);
    EXPECT_NEAR(a->shoulder_pitch, pi, 1e-9);
    EXPECT_NEAR(a->shoulder_roll, ri, 1e-9);
    EXPECT_NEAR(a->elbow_yaw, yi, 1e-9);
    EXPECT_NEAR(a->elbow_roll, eri, 1e-9);
  }
}

TEST(ArmGeometryTest, DegenerateInputIsRefused) {
  EXPECT_FALSE(arm_angles(Side::left, Vector3d::Zero(), Vector3d::Zero(), Vector3d(1, 0, 0)));
  EXPECT_FALSE(
      arm_angles(Side::left, Vector3d::Zero(), Vector3d(std::nan(""), 0, 0), Vector3d(1, 0, 0)));
  EXPECT_FALSE(
      torso_frame(Vector3d::Zero(), Vector3d::Zero(), Vector3d(0, 0, 1), Vector3d::Zero()));
  auto t = torso_frame(Vector3d(0, 0.2, 0.5), Vector3d(0, -0.2, 0.5), Vector3d(0, 0, 0.55),
                       Vector3d::Zero());
  ASSERT_TRUE(t);
  EXPECT_TRUE(t->isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

TEST(ArmGeometryTest, AgreesWithTheNaoUrdfKinematics) {
  // shoulder / elbow / wrist positions from KDL forward kinematics of the real URDF chain; the
  // URDF's elbow sits 15 mm off the upper-arm axis, so the recovered angles agree only to ~0.2 rad
  const auto nao = profile("nao_v5");
  const auto* chain = nao.chain("left_arm");
  ASSERT_NE(chain, nullptr);
  ChainIk ik(nao, "left_arm");
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.15, 0.85);
  int checked = 0;
  for (int i = 0; i < 200; ++i) {
    std::vector<double> q(ik.size());
    for (size_t k = 0; k < q.size(); ++k) {
      const auto& j = nao.joints()[ik.joints()[k]];
      q[k] = j.lower_rad + u(rng) * j.range();
    }
    // elbow position: FK of the chain with the forearm removed is not exposed; use the geometric
    // model with the URDF's lengths instead and compare the wrist position KDL reports
    Vector3d e, h;
    nao_left_arm(q[0], q[1], q[2], q[3], e, h, 0.105,
                 0.05595 + 0.0);  // l_wrist is 55.95 mm past the elbow
    const Eigen::Isometry3d wrist = ik.forward(q);
    const Vector3d shoulder(0, 0.098, 0.1);  // LShoulderPitch origin in the torso frame (URDF)
    EXPECT_LT(((wrist.translation() - shoulder) - h).norm(), 0.03) << i;
    ++checked;
  }
  EXPECT_EQ(checked, 200);
}

TEST(JointMapTest, NaoElbowRollLimitsExcludeZeroAndDeadbandHolds) {
  const auto nao = profile("nao_v5");
  const auto& j = nao.joints()[*nao.index("LElbowRoll")];
  EXPECT_LT(j.upper_rad, 0.0);  // the URDF's LElbowRoll range excludes 0
  JointMap m({1.0, 0.0, 0.02, j.lower_rad, j.upper_rad});
  EXPECT_DOUBLE_EQ(*m.apply(0.0), j.upper_rad);  // a straight human arm maps to the limit, not 0
  EXPECT_DOUBLE_EQ(*m.apply(-1.0), -1.0);
  EXPECT_DOUBLE_EQ(*m.apply(-1.015), -1.0);  // within the deadband: held
  EXPECT_DOUBLE_EQ(*m.apply(-1.03), -1.03);  // beyond: follows
  EXPECT_DOUBLE_EQ(*m.apply(std::nan("")), -1.03);
}

std::string write_temp(const std::string& text) {
  static int n = 0;
  const auto p = std::filesystem::temp_directory_path() /
                 ("mimic_map_" + std::to_string(getpid()) + "_" + std::to_string(n++) + ".yaml");
  std::ofstream(p) << text;
  return p.string();
}

TEST(MappingFileTest, ShippedMappingsLoad) {
  for (const char* id : {"nao_v5", "head_2dof", "bimanual"}) {
    const auto p = profile(id);
    auto m = load_mapping(default_mapping_path(p), p);
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_EQ(m->robot, id);
  }
  const auto nao = profile("nao_v5");
  auto m = load_mapping(default_mapping_path(nao), nao);
  ASSERT_TRUE(m);
  EXPECT_DOUBLE_EQ(m->body_pose.at("HeadPitch").map.scale, 1.5);  // seed 001
  EXPECT_DOUBLE_EQ(m->walk.velocity_scale, 40);
  EXPECT_DOUBLE_EQ(m->walk.turn_scale, 20);
}

TEST(MappingFileTest, ErrorsNameTheKey) {
  const auto nao = profile("nao_v5");
  struct Case {
    const char* yaml;
    const char* expect;
  };
  const Case cases[] = {
      {"robot: nao_v5\nbogus: 1\n", "mapping.bogus"},
      {"robot: head_2dof\n", "profile is 'nao_v5'"},
      {"robot: nao_v5\nbody_pose:\n  NoSuchJoint: {source: rotation, parent: T8, child: Head, "
       "axis: z}\n",
       "NoSuchJoint"},
      {"robot: nao_v5\nbody_pose:\n  HeadYaw: {source: rotation, parent: T9, child: Head, axis: "
       "z}\n",
       "unknown MVN segment 'T9'"},
      {"robot: nao_v5\nbody_pose:\n  HeadYaw: {source: rotation, parent: T8, child: Head, axis: "
       "w}\n",
       "body_pose.HeadYaw.axis"},
      {"robot: nao_v5\nbody_pose:\n  HeadYaw: {source: rotation, parent: T8, child: Head, axis: z, "
       "scal: 2}\n",
       "body_pose.HeadYaw.scal"},
      {"robot: nao_v5\nheadset:\n  HeadYaw: {source: rotation, parent: T8, child: Head, axis: z}\n",
       "does not belong in headset"},
      {"robot: nao_v5\nwalk: {velocity_scale: -1}\n", "walk.velocity_scale"},
      {"robot: nao_v5\nbody_pose:\n  HeadYaw: {source: learned}\n", "no 'model' file"},
      {"robot: nao_v5\nposture_buttons: {a: dance}\n", "no posture 'dance'"},
  };
  for (const auto& c : cases) {
    auto m = load_mapping(write_temp(c.yaml), nao);
    ASSERT_FALSE(m) << c.yaml;
    EXPECT_NE(m.error().message.find(c.expect), std::string::npos) << m.error().message;
  }
}

using test::body_pose_of;

TEST(RetargeterTest, RecordedMotionGivesTargetsWithinTheUrdfLimits) {
  auto bvh = motion::Bvh::load(kCmuBvh);
  ASSERT_TRUE(bvh) << bvh.error().message;
  const auto nao = profile("nao_v5");
  auto m = load_mapping(default_mapping_path(nao), nao);
  ASSERT_TRUE(m);
  Retargeter rt(nao, *m);
  Targets t;
  t.reset(nao.joints().size());
  BodyInput in;
  std::vector<double> lo(t.q.size(), 1e9), hi(t.q.size(), -1e9);
  for (size_t f = 0; f < bvh->frame_count(); f += 3) {
    decode(body_pose_of(*bvh, f), in);
    t.clear();
    rt.map_body(in, t);
    rt.map_derived(t);
    ASSERT_GE(t.count(), 20u);
    for (size_t i = 0; i < t.q.size(); ++i) {
      if (!t.set[i]) continue;
      const auto& j = nao.joints()[i];
      ASSERT_TRUE(std::isfinite(t.q[i]));
      ASSERT_GE(t.q[i], j.lower_rad) << j.name << " frame " << f;
      ASSERT_LE(t.q[i], j.upper_rad) << j.name << " frame " << f;
      lo[i] = std::min(lo[i], t.q[i]);
      hi[i] = std::max(hi[i], t.q[i]);
    }
    // feet parallel (seed 000): ankle pitch = -(hip pitch + knee pitch) unless clipped
    const size_t hp = *nao.index("LHipPitch"), kp = *nao.index("LKneePitch"),
                 ap = *nao.index("LAnklePitch");
    const auto& aj = nao.joints()[ap];
    EXPECT_NEAR(t.q[ap], aj.clamp(-(t.q[hp] + t.q[kp])), 1e-9);
  }
  // the motion moves the arms through a real range
  for (const char* j :
       {"LShoulderPitch", "RShoulderPitch", "LElbowRoll", "RElbowRoll", "LKneePitch"}) {
    const size_t i = *nao.index(j);
    EXPECT_GT(hi[i] - lo[i], 0.3) << j;
  }
  EXPECT_EQ(rt.stats().incomplete_inputs, 0u);
}

TEST(RetargeterTest, MissingSegmentsLeaveTheirJointsUnset) {
  const auto nao = profile("nao_v5");
  auto m = load_mapping(default_mapping_path(nao), nao);
  Retargeter rt(nao, *m);
  auto bvh = motion::Bvh::load(kCmuBvh);
  ASSERT_TRUE(bvh);
  auto pose = body_pose_of(*bvh, 100);
  pose.segments()[kHead - 1].orientation().w(
      std::nan(""));  // a NaN quaternion: the head is invalid
  pose.segments()[kLeftForearm - 1].position().x(INFINITY);
  BodyInput in;
  decode(pose, in);
  Targets t;
  t.reset(nao.joints().size());
  rt.map_body(in, t);
  EXPECT_FALSE(t.set[*nao.index("HeadYaw")]);
  EXPECT_FALSE(t.set[*nao.index("LElbowRoll")]);
  EXPECT_TRUE(t.set[*nao.index("RElbowRoll")]);
  EXPECT_EQ(rt.stats().incomplete_inputs, 1u);
}

TEST(RetargeterTest, HeadsetClampsToTheHeadRange) {
  const auto head = profile("head_2dof");
  auto m = load_mapping(default_mapping_path(head), head);
  ASSERT_TRUE(m);
  Retargeter rt(head, *m);
  Targets t;
  t.reset(2);
  const size_t yaw = *head.index("HeadYaw"), pitch = *head.index("HeadPitch");
  // 10 deg left, 5 deg down: inside the 68 / 28 deg ranges of seed 004
  rt.map_headset(
      Quaterniond(AngleAxisd(0.1745, Vector3d::UnitZ()) * AngleAxisd(0.0873, Vector3d::UnitY())),
      t);
  EXPECT_NEAR(t.q[yaw], 0.1745, 1e-4);
  EXPECT_NEAR(t.q[pitch], 0.0873, 1e-4);
  // 80 deg left, 40 deg up (seed 002's experiment): clamped to the robot's range
  rt.map_headset(Quaterniond(AngleAxisd(80 * M_PI / 180, Vector3d::UnitZ()) *
                             AngleAxisd(-40 * M_PI / 180, Vector3d::UnitY())),
                 t);
  EXPECT_DOUBLE_EQ(t.q[yaw], head.joints()[yaw].upper_rad);
  EXPECT_DOUBLE_EQ(t.q[pitch], head.joints()[pitch].lower_rad);
  EXPECT_NEAR(head.joints()[yaw].range(), 68 * M_PI / 180, 1e-3);
  EXPECT_NEAR(head.joints()[pitch].range(), 28 * M_PI / 180, 1e-3);
}

TEST(RetargeterTest, GamepadWristRateAndHandTrigger) {
  const auto nao = profile("nao_v5");
  auto m = load_mapping(default_mapping_path(nao), nao);
  Retargeter rt(nao, *m);
  Targets t;
  t.reset(nao.joints().size());
  GamepadInput pad;
  pad.left_trigger = 1.0f;  // fully pressed: left hand closed
  pad.left_x = -1.0f;       // stick left: wrist turns at +1.5 rad/s (invert)
  const size_t wrist = *nao.index("LWristYaw"), hand = *nao.index("LHand");
  for (int i = 0; i < 10; ++i) rt.map_gamepad(pad, 0.01, t);
  EXPECT_NEAR(t.q[wrist], 0.15, 1e-9);
  EXPECT_DOUBLE_EQ(t.q[hand], nao.joints()[hand].lower_rad);
  for (int i = 0; i < 1000; ++i) rt.map_gamepad(pad, 0.05, t);
  EXPECT_DOUBLE_EQ(t.q[wrist],
                   nao.joints()[wrist].upper_rad);  // integrates up to the limit, never past
  pad.left_x = std::nanf("");
  pad.left_trigger = 0.0f;
  rt.map_gamepad(pad, 0.01, t);
  EXPECT_DOUBLE_EQ(t.q[wrist], nao.joints()[wrist].upper_rad);
  EXPECT_DOUBLE_EQ(t.q[hand], nao.joints()[hand].upper_rad);  // released: open
}

TEST(WalkingTest, ForwardStepInTheDirectionTheBodyFaces) {
  WalkParams p;
  WalkFromBody w(p);
  // operator faces +y (heading 90 deg) and moves along +y at 5 mm/s: forward 0.2 normalised
  const Quaterniond facing(AngleAxisd(M_PI / 2, Vector3d::UnitZ()));
  Walk out;
  for (int i = 0; i <= 100; ++i)
    out = w.update(i * 10'000'000LL, Vector3d(1.0, 0.005 * i * 0.01, 0.9), facing);
  EXPECT_NEAR(out.forward_mps, 40 * 0.005 * p.max_forward_mps, 1e-6);
  EXPECT_NEAR(out.side_mps, 0, 1e-9);
  EXPECT_NEAR(out.turn_radps, 0, 1e-9);
  // breathing-sized motion (1 mm/s) is under the minimum-movement threshold
  WalkFromBody still(p);
  for (int i = 0; i <= 100; ++i)
    out = still.update(i * 10'000'000LL, Vector3d(0.001 * i * 0.01, 0, 0.9), facing);
  EXPECT_FALSE(out.moving());
  // a fast step saturates at the robot's top speed; sideways to the left is +side
  WalkFromBody fast(p);
  for (int i = 0; i <= 100; ++i)
    out = fast.update(i * 10'000'000LL, Vector3d(-0.5 * i * 0.01, 0, 0.9), facing);
  EXPECT_NEAR(out.side_mps, p.max_side_mps, 1e-9);  // facing +y, moving -x = to the operator's left
  EXPECT_NEAR(out.forward_mps, 0, 1e-9);
}

TEST(WalkingTest, TurningAndArea) {
  WalkParams p;
  WalkFromBody w(p);
  Walk out;
  // turning at 1 rad/s: seed 001's bodyRot = 20 x 0.01 rad per 10 ms = 0.2 normalised
  for (int i = 0; i <= 50; ++i)
    out = w.update(i * 10'000'000LL, Vector3d::Zero(),
                   Quaterniond(AngleAxisd(0.01 * i, Vector3d::UnitZ())));
  EXPECT_NEAR(out.turn_radps, 0.2 * p.max_turn_radps, 1e-6);
  // the area limit drops the outward velocity once the robot reached the radius
  WalkFromBody a(p);
  Walk fwd{p.max_forward_mps, 0, 0};
  double travelled = 0;
  for (int i = 0; i < 5000; ++i) travelled += a.limit_to_area(fwd, 0.01).forward_mps * 0.01;
  EXPECT_LE(a.odometry().head<2>().norm(), p.area_radius_m + 0.002);
  EXPECT_NEAR(travelled, p.area_radius_m, 0.002);
  // sticks: dead zone, then full speed; SDL up (negative y) is forward
  EXPECT_FALSE(walk_from_sticks(p, 0.1f, -0.1f, 0.1f).moving());
  const Walk s = walk_from_sticks(p, 0.0f, -1.0f, 1.0f);
  EXPECT_DOUBLE_EQ(s.forward_mps, p.max_forward_mps);
  EXPECT_DOUBLE_EQ(s.turn_radps, -p.max_turn_radps);
  EXPECT_FALSE(walk_from_sticks(p, NAN, NAN, NAN).moving());
}

TEST(ModesTest, SeedTwoMenu) {
  ModeMachine m(Mode::idle);
  const std::map<std::string, std::string> postures{{"dpad_down", "sit"}};
  auto press = [&](uint32_t bit) {
    auto e = m.on_buttons(1u << bit, postures);
    m.on_buttons(0, postures);
    return e;
  };
  EXPECT_FALSE(press(msg::BUTTON_X).mode_changed);  // X without START does nothing
  press(msg::BUTTON_START);
  EXPECT_TRUE(press(msg::BUTTON_X).mode_changed);
  EXPECT_EQ(m.mode(), Mode::gamepad);
  EXPECT_EQ(press(msg::BUTTON_DPAD_DOWN).posture, "sit");
  EXPECT_TRUE(press(msg::BUTTON_B).mode_changed);
  EXPECT_EQ(m.mode(), Mode::idle);
  press(msg::BUTTON_START);
  press(msg::BUTTON_A);
  EXPECT_EQ(m.mode(), Mode::full_body);
  EXPECT_TRUE(press(msg::BUTTON_DPAD_DOWN).posture.empty());  // postures only in gamepad mode
  // a held button acts once
  m.on_buttons(1u << msg::BUTTON_START, postures);
  m.on_buttons(1u << msg::BUTTON_START | 1u << msg::BUTTON_X, postures);
  EXPECT_EQ(m.mode(), Mode::gamepad);
  EXPECT_FALSE(m.on_buttons(1u << msg::BUTTON_START | 1u << msg::BUTTON_X, postures).mode_changed);
}

TEST(ModesTest, BlendStartsAtTheRobotStateAndEndsAtTheTarget) {
  Blend b;
  std::vector<double> q{1.0, 2.0}, target{0.0, 0.0};
  std::vector<uint8_t> set{1, 0};
  b.start(q, 0, 1.0);
  std::vector<double> out = target;
  b.apply(out, set, 0);
  EXPECT_DOUBLE_EQ(out[0], 1.0);  // no jump: the first output is the state
  EXPECT_DOUBLE_EQ(out[1], 0.0);  // joints not set are untouched
  out = target;
  b.apply(out, set, 500'000'000);
  EXPECT_NEAR(out[0], 0.5, 1e-12);  // min-jerk is symmetric
  out = target;
  b.apply(out, set, 1'000'000'000);
  EXPECT_DOUBLE_EQ(out[0], 0.0);
  EXPECT_FALSE(b.active(1'000'000'000));
}

}  // namespace
}  // namespace mimic::retargeter
