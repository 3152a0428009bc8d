// BVH parsing and forward kinematics on the real CMU recording 01_01 (Debian assimp-testmodels).
#include <gtest/gtest.h>

#include "mimic/motion/body_model.hpp"

namespace mimic::motion {
namespace {

const char* kCmu0101 = "/usr/share/assimp/models/BVH/01_01.bvh";

TEST(BvhTest, LoadsTheCmuRecording) {
  auto sut = Bvh::load(kCmu0101);
  ASSERT_TRUE(sut) << sut.error().message;
  EXPECT_EQ(sut->frame_count(), 2752u);
  EXPECT_NEAR(sut->frame_time_s(), 1.0 / 120.0, 1e-6);
  EXPECT_EQ(sut->channel_count(), 6u + 30u * 3u);  // root 6 + 30 joints x 3
  EXPECT_GE(sut->index("LeftHand"), 0);
  EXPECT_GE(sut->index("Head_end"), 0);
}

TEST(BvhTest, BoneLengthsStayConstantOverTheWholeRecording) {
  auto sut = Bvh::load(kCmu0101);
  ASSERT_TRUE(sut);
  const int elbow = sut->index("LeftForeArm"), wrist = sut->index("LeftHand");
  const double rest = sut->joints()[static_cast<size_t>(wrist)].offset_m.norm();
  EXPECT_GT(rest, 0.1);
  for (size_t f = 0; f < sut->frame_count(); f += 97) {
    const auto p = sut->pose(f);
    const double len = (p.world[static_cast<size_t>(wrist)].translation() -
                        p.world[static_cast<size_t>(elbow)].translation())
                           .norm();
    EXPECT_NEAR(len, rest, 1e-9) << "frame " << f;
  }
}

TEST(BodyModelTest, OperatorFrameIsXForwardYLeftZUp) {
  auto bvh = Bvh::load(kCmu0101);
  ASSERT_TRUE(bvh);
  const auto rest = bvh->pose_of(std::vector<double>(bvh->channel_count(), 0.0));
  auto seg = mvn_segments(*bvh, rest);
  ASSERT_TRUE(seg) << seg.error().message;
  const auto& pelvis = (*seg)[0];
  const auto& head = (*seg)[6];
  const auto& left_upper_leg = (*seg)[19];
  EXPECT_GT(head.position_m.z() - pelvis.position_m.z(), 0.4) << "head above pelvis";
  EXPECT_GT(left_upper_leg.position_m.y() - pelvis.position_m.y(), 0.05) << "left is +y";
  EXPECT_NEAR(head.orientation.angularDistance(Eigen::Quaterniond::Identity()), 0.0, 1e-12)
      << "rest pose = identity orientations";
}

TEST(BodyModelTest, Body25PointsAreAnatomicallyOrdered) {
  auto bvh = Bvh::load(kCmu0101);
  ASSERT_TRUE(bvh);
  auto sut = body25_points(*bvh, bvh->pose(600));
  ASSERT_TRUE(sut) << sut.error().message;
  const auto& k = *sut;
  EXPECT_GT(k[0].z(), k[8].z());                  // nose above mid hip
  EXPECT_GT(k[1].z(), k[10].z());                 // neck above right knee
  EXPECT_GT(k[10].z(), k[11].z());                // knee above ankle
  EXPECT_NEAR((k[2] - k[5]).norm(), 0.35, 0.15);  // shoulder width
}

TEST(BvhTest, MalformedFilesAreClearErrors) {
  EXPECT_FALSE(Bvh::parse("HIERARCHY\nROOT Hips\n{\nOFFSET 0 0\n"));
  EXPECT_FALSE(Bvh::parse("HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 1 Wrotation\n}\n"));
  auto nan = Bvh::parse(
      "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame "
      "Time: 0.01\nnan\n");
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.error().message.find("bad number"), std::string::npos) << nan.error().message;
  EXPECT_FALSE(Bvh::load("/nonexistent.bvh"));
}

}  // namespace
}  // namespace mimic::motion
