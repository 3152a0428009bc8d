#pragma once
// Where the body models mimic speaks (Xsens MVN's 23 segments, OpenPose BODY_25) come from in a
// CMU BVH skeleton, and the frame change from BVH (Y up) to mimic's operator frame (MVN: X forward,
// Y left, Z up). Used by `mimic replay` and by tests that need ground truth.
#include <Eigen/Geometry>

#include <array>
#include <optional>

#include "mimic/motion/bvh.hpp"

namespace mimic::motion {

// MVN segment ids (1-based) and the CMU BVH joint whose frame drives each.
struct MvnSegment {
  uint32_t id;
  const char* mvn_name;
  const char* cmu_joint;
};
extern const std::array<MvnSegment, 23> kMvnSegments;

// BVH (CMU: x left, y up, z forward) -> operator frame (x forward, y left, z up).
const Eigen::Matrix3d& bvh_to_operator();

// A segment's pose in the operator frame: position of the joint origin, and its orientation with
// the BVH rest pose as identity (MVN's convention: segment axes align with the world in the
// calibration pose).
struct SegmentPose {
  Eigen::Vector3d position_m;
  Eigen::Quaterniond orientation;
};
SegmentPose operator_pose(const Eigen::Isometry3d& bvh_world);

// The 23 MVN segments of a BVH frame, in the operator frame. Fails if the skeleton lacks a joint.
Expected<std::array<SegmentPose, 23>> mvn_segments(const Bvh& bvh, const BvhPose& pose);

// OpenPose BODY_25 keypoints (3D, operator frame) of a BVH frame. Joints the CMU skeleton does not
// have (eyes, ears, nose, toes, heels) are placed at fixed offsets in the head / foot frames.
Expected<std::array<Eigen::Vector3d, 25>> body25_points(const Bvh& bvh, const BvhPose& pose);

}  // namespace mimic::motion
