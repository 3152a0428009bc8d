// Robot profiles: limits come from the real URDFs, chains are built from them, bad profiles are
// clear errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <kdl/chainfksolverpos_recursive.hpp>

#include "mimic/robot_model/profile.hpp"

namespace mimic::robot_model {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(RobotProfileTest, NaoLimitsAreReadFromTheUrdf) {
  auto sut = RobotProfile::load_by_id("nao_v5");
  ASSERT_TRUE(sut) << sut.error().message;
  EXPECT_EQ(sut->joints().size(), 26u);
  const auto& lelbow = sut->joints()[*sut->index("LElbowRoll")];
  EXPECT_DOUBLE_EQ(lelbow.lower_rad, -1.54462);
  EXPECT_DOUBLE_EQ(lelbow.upper_rad, -0.0349066);
  EXPECT_LT(lelbow.upper_rad, 0.0) << "NAO's ElbowRoll range excludes 0";
  EXPECT_GT(sut->joints()[*sut->index("RElbowRoll")].lower_rad, 0.0);
  EXPECT_DOUBLE_EQ(sut->joints()[*sut->index("HeadYaw")].velocity_radps, 8.26797);
  EXPECT_DOUBLE_EQ(sut->joints()[*sut->index("LHand")].acceleration_radps2, 20.0);
  EXPECT_DOUBLE_EQ(sut->joints()[*sut->index("HeadYaw")].acceleration_radps2, 40.0);
}

TEST(RobotProfileTest, NaoArmChainHasTheUrdfLinkLengths) {
  auto sut = RobotProfile::load_by_id("nao_v5");
  ASSERT_TRUE(sut);
  const ChainInfo* arm = sut->chain("left_arm");
  ASSERT_NE(arm, nullptr);
  ASSERT_EQ(arm->joints.size(), 5u);
  EXPECT_EQ(sut->joints()[arm->joints[0]].name, "LShoulderPitch");
  EXPECT_EQ(sut->joints()[arm->joints[4]].name, "LWristYaw");
  // shoulder -> elbow -> wrist distances at zero angles: upper arm 105 mm, forearm 55.95 mm
  KDL::ChainFkSolverPos_recursive fk(arm->kdl);
  KDL::JntArray q(arm->kdl.getNrOfJoints());
  std::vector<KDL::Frame> frames(arm->kdl.getNrOfSegments());
  ASSERT_GE(fk.JntToCart(q, frames), 0);
  std::vector<KDL::Vector> joint_origins;
  for (size_t s = 0; s < arm->kdl.getNrOfSegments(); ++s) {
    if (arm->kdl.getSegment(static_cast<unsigned>(s)).getJoint().getType() != KDL::Joint::Fixed) {
      joint_origins.push_back(
          (s == 0 ? KDL::Frame::Identity() : frames[s - 1]) *
          arm->kdl.getSegment(static_cast<unsigned>(s)).getJoint().JointOrigin());
    }
  }
  ASSERT_EQ(joint_origins.size(), 5u);
  // at zero angles the arm points forward (+x): upper arm and forearm lengths are x offsets
  EXPECT_NEAR((joint_origins[2] - joint_origins[1]).x(), 0.105, 1e-9);    // shoulder -> elbow
  EXPECT_NEAR((joint_origins[4] - joint_origins[3]).x(), 0.05595, 1e-9);  // elbow -> wrist
}

TEST(RobotProfileTest, ShippedPosturesAreWithinLimits) {
  for (const char* id : {"nao_v5", "head_2dof", "bimanual"}) {
    auto sut = RobotProfile::load_by_id(id);
    ASSERT_TRUE(sut) << id << ": " << sut.error().message;
    EXPECT_FALSE(sut->postures().empty()) << id;
    for (const auto& [name, q] : sut->postures())
      EXPECT_TRUE(sut->within_limits(q)) << id << "/" << name;
    EXPECT_TRUE(sut->posture());  // the neutral one
  }
}

TEST(RobotProfileTest, HeadHasTheRangesOfSeed004) {
  auto sut = RobotProfile::load_by_id("head_2dof");
  ASSERT_TRUE(sut);
  EXPECT_NEAR(sut->joints()[0].range(), 68 * kDeg, 1e-5);
  EXPECT_NEAR(sut->joints()[1].range(), 28 * kDeg, 1e-5);
}

TEST(RobotProfileTest, BimanualArmsAreSixDofChains) {
  auto sut = RobotProfile::load_by_id("bimanual");
  ASSERT_TRUE(sut);
  ASSERT_NE(sut->chain("left_arm"), nullptr);
  EXPECT_EQ(sut->chain("left_arm")->kdl.getNrOfJoints(), 6u);
  EXPECT_EQ(sut->chain("right_arm")->joints.size(), 6u);
}

std::string write_profile(const std::string& name, const std::string& body) {
  const std::string path = testing::TempDir() + "/" + name + ".yaml";
  std::ofstream(path)
      << "id: broken\nurdf: " << PROJECT_ROBOTS_DIR << "/head_2dof/head_2dof.urdf\n"
      << "base_link: base\njoints: [HeadYaw, HeadPitch]\nacceleration_limit_radps2: 5\n"
      << body;
  return path;
}

TEST(RobotProfileTest, BadProfilesAreErrorsThatSayWhat) {
  auto unknown = RobotProfile::load(write_profile("unknown_key", "speed: 3\n"));
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("unknown key 'speed'"), std::string::npos)
      << unknown.error().message;
  auto bad_joint =
      RobotProfile::load(write_profile("bad_posture", "postures: {up: {HeadPitch: 1.0}}\n"));
  ASSERT_FALSE(bad_joint);
  EXPECT_NE(bad_joint.error().message.find("postures.up.HeadPitch"), std::string::npos)
      << bad_joint.error().message;
  auto no_chain =
      RobotProfile::load(write_profile("bad_chain", "chains: {arm: {base: base, tip: hand}}\n"));
  ASSERT_FALSE(no_chain);
  EXPECT_NE(no_chain.error().message.find("no chain"), std::string::npos);
  EXPECT_FALSE(RobotProfile::load_by_id("no_such_robot"));
}

// A limit that is infinite, NaN, zero or negative would switch the limit off (or freeze the joint):
// each is an error that names its key.
TEST(RobotProfileTest, AccelerationLimitsThatAreNotFiniteAndPositiveAreErrorsNamingTheKey) {
  for (const std::string v : {".inf", "-.inf", ".nan", "0", "-3"}) {
    auto per_joint = RobotProfile::load(
        write_profile("acc_joint", "acceleration_limits: {HeadPitch: " + v + "}\n"));
    ASSERT_FALSE(per_joint) << v;
    EXPECT_NE(per_joint.error().message.find("acceleration_limits.HeadPitch"), std::string::npos)
        << v << ": " << per_joint.error().message;
  }
  const std::string path = testing::TempDir() + "/acc_default.yaml";
  std::ofstream(path)
      << "id: broken\nurdf: " << PROJECT_ROBOTS_DIR << "/head_2dof/head_2dof.urdf\n"
      << "base_link: base\njoints: [HeadYaw, HeadPitch]\nacceleration_limit_radps2: .inf\n";
  auto global = RobotProfile::load(path);
  ASSERT_FALSE(global);
  EXPECT_NE(global.error().message.find("acceleration_limit_radps2"), std::string::npos)
      << global.error().message;
  auto fine =
      RobotProfile::load(write_profile("acc_ok", "acceleration_limits: {HeadPitch: 7.5}\n"));
  ASSERT_TRUE(fine) << fine.error().message;
  EXPECT_DOUBLE_EQ(fine->joints()[*fine->index("HeadPitch")].acceleration_radps2, 7.5);
}

}  // namespace
}  // namespace mimic::robot_model
