#pragma once
// Palm frame from the 21 OpenPose hand keypoints (seed 003, eqs. 1-5), as a proper rotation.
//
//   K_l = P_iP_j x P_iP_k for the triangles (1,17,5), (1,17,9), (0,13,5), (0,9,2)      (eq. 2)
//   Z   = normalise(mean K_l)                                                          (eq. 3)
//   X   = P_0 -> mean(P_5, P_9, P_13, P_17)                                             (eq. 4)
//   Y   = Z x X,  X = Y x Z                                                            (eq. 5)
//
// Deviation from the paper, on purpose: the paper negates all three axes ("the negative vectors
// form M"); -[X Y Z] has determinant -1, a reflection, not a rotation. Instead the triangle normal
// is oriented per hand so that, for both hands:
//   X points from the wrist to the fingers,
//   Z is the palm normal pointing out of the palm (the grasping side),
//   Y = Z x X, so the frame is right-handed: Y points towards the thumb on the LEFT hand and
//   towards the little finger on the RIGHT hand (mirror-image hands cannot share both a palm-normal
//   and a thumb-axis convention in a right-handed frame).
// The triangle normals of eq. 2 point out of the palm for a left hand and out of the back of the
// hand for a right hand, so the right hand's Z is the negated mean.
#include <Eigen/Geometry>

#include <array>
#include <optional>

namespace mimic::pose_estimator {

enum class Hand { left, right };

using HandPoints = std::array<Eigen::Vector3d, 21>;
using HandPresent = std::array<bool, 21>;

// The palm frame's rotation (columns X, Y, Z in the points' frame), or nullopt when the wrist or a
// finger base (0, 5, 9, 13, 17) is missing, fewer than two of the four triangles are complete,
// or the geometry is degenerate (collinear points).
std::optional<Eigen::Matrix3d> palm_frame(const HandPoints& p, const HandPresent& present,
                                          Hand hand);

}  // namespace mimic::pose_estimator
