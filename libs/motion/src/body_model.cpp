#include "mimic/motion/body_model.hpp"

namespace mimic::motion {

const std::array<MvnSegment, 23> kMvnSegments = {{
    {1, "Pelvis", "Hips"},
    {2, "L5", "LowerBack"},
    {3, "L3", "Spine"},
    {4, "T12", "Spine"},
    {5, "T8", "Spine1"},
    {6, "Neck", "Neck"},
    {7, "Head", "Head"},
    {8, "RightShoulder", "RightShoulder"},
    {9, "RightUpperArm", "RightArm"},
    {10, "RightForearm", "RightForeArm"},
    {11, "RightHand", "RightHand"},
    {12, "LeftShoulder", "LeftShoulder"},
    {13, "LeftUpperArm", "LeftArm"},
    {14, "LeftForearm", "LeftForeArm"},
    {15, "LeftHand", "LeftHand"},
    {16, "RightUpperLeg", "RightUpLeg"},
    {17, "RightLowerLeg", "RightLeg"},
    {18, "RightFoot", "RightFoot"},
    {19, "RightToe", "RightToeBase"},
    {20, "LeftUpperLeg", "LeftUpLeg"},
    {21, "LeftLowerLeg", "LeftLeg"},
    {22, "LeftFoot", "LeftFoot"},
    {23, "LeftToe", "LeftToeBase"},
}};

const Eigen::Matrix3d& bvh_to_operator() {
  // rows: operator x = bvh z, operator y = bvh x, operator z = bvh y (a proper rotation)
  static const Eigen::Matrix3d c = (Eigen::Matrix3d() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished();
  return c;
}

SegmentPose operator_pose(const Eigen::Isometry3d& bvh_world) {
  const Eigen::Matrix3d& c = bvh_to_operator();
  SegmentPose s;
  s.position_m = c * bvh_world.translation();
  s.orientation = Eigen::Quaterniond(c * bvh_world.linear() * c.transpose()).normalized();
  return s;
}

namespace {
Expected<int> need(const Bvh& bvh, const char* name) {
  const int i = bvh.index(name);
  if (i < 0) return fail(std::string("BVH skeleton has no joint '") + name + "'");
  return i;
}
}  // namespace

Expected<std::array<SegmentPose, 23>> mvn_segments(const Bvh& bvh, const BvhPose& pose) {
  std::array<SegmentPose, 23> out;
  for (size_t s = 0; s < kMvnSegments.size(); ++s) {
    auto i = need(bvh, kMvnSegments[s].cmu_joint);
    if (!i) return fail(i.error().message);
    out[s] = operator_pose(pose.world[static_cast<size_t>(*i)]);
  }
  return out;
}

Expected<std::array<Eigen::Vector3d, 25>> body25_points(const Bvh& bvh, const BvhPose& pose) {
  struct Src {
    const char* joint;
    Eigen::Vector3d local;  // offset in that joint's BVH frame (x left, y up, z forward), metres
  };
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  const std::array<Src, 25> src = {{
      {"Head", {0.0, 0.06, 0.10}},          // 0 Nose
      {"Neck1", o},                         // 1 Neck
      {"RightArm", o},                      // 2 RShoulder
      {"RightForeArm", o},                  // 3 RElbow
      {"RightHand", o},                     // 4 RWrist
      {"LeftArm", o},                       // 5 LShoulder
      {"LeftForeArm", o},                   // 6 LElbow
      {"LeftHand", o},                      // 7 LWrist
      {"Hips", o},                          // 8 MidHip
      {"RightUpLeg", o},                    // 9 RHip
      {"RightLeg", o},                      // 10 RKnee
      {"RightFoot", o},                     // 11 RAnkle
      {"LeftUpLeg", o},                     // 12 LHip
      {"LeftLeg", o},                       // 13 LKnee
      {"LeftFoot", o},                      // 14 LAnkle
      {"Head", {-0.03, 0.09, 0.08}},        // 15 REye
      {"Head", {0.03, 0.09, 0.08}},         // 16 LEye
      {"Head", {-0.075, 0.07, 0.0}},        // 17 REar
      {"Head", {0.075, 0.07, 0.0}},         // 18 LEar
      {"LeftToeBase_end", o},               // 19 LBigToe
      {"LeftToeBase", {0.03, 0.0, 0.0}},    // 20 LSmallToe
      {"LeftFoot", {0.0, -0.05, -0.05}},    // 21 LHeel
      {"RightToeBase_end", o},              // 22 RBigToe
      {"RightToeBase", {-0.03, 0.0, 0.0}},  // 23 RSmallToe
      {"RightFoot", {0.0, -0.05, -0.05}},   // 24 RHeel
  }};
  std::array<Eigen::Vector3d, 25> out;
  for (size_t k = 0; k < src.size(); ++k) {
    auto i = need(bvh, src[k].joint);
    if (!i) return fail(i.error().message);
    out[k] = bvh_to_operator() * (pose.world[static_cast<size_t>(*i)] * src[k].local);
  }
  return out;
}

}  // namespace mimic::motion
