#pragma once
// Geometric arm angles from shoulder, elbow and hand positions (seed 002 section 4.4, after
// Assad-Uz-Zaman), expressed as NAO joint angles (seed 002 Table 2 corrections).
//
// Positions are given in the operator's torso frame (x forward, y left, z up; origin anywhere).
// NAO's arm chain is R = Ry(ShoulderPitch) Rz(ShoulderRoll) Rx(ElbowYaw) Rz(ElbowRoll) with the
// upper arm along x, so the upper-arm direction u = (cos p cos r, sin r, -sin p cos r) gives
// pitch = atan2(-u_z, u_x) and roll = asin(u_y) — seed 002's theta_2 and theta_1 - 90 deg measured
// in this frame. The elbow roll is the cosine rule's interior angle theta_4 with Table 2's
// correction (L: theta_4 - 180 deg, R: 180 deg - theta_4). The elbow yaw is the angle of the
// forearm about the upper arm (seed 002's theta_3, the angle between the plane through the upper
// arm and the forearm); it is undefined when the arm is straight and then keeps its last value.
// The right arm is the mirror image of the left (y -> -y, roll and yaw negated).
#include <Eigen/Core>
#include <optional>

namespace mimic::retargeter {

enum class Side { left, right };

struct ArmAngles {
  double shoulder_pitch = 0;
  double shoulder_roll = 0;
  double elbow_yaw = 0;
  double elbow_roll = 0;
  bool elbow_yaw_defined = true;  // false: arm (nearly) straight, elbow_yaw is the previous value
};

// A torso frame (columns x forward, y left, z up) from body points: z from hips to neck, y from
// the right to the left shoulder, made orthonormal. Nullopt when the points are degenerate.
std::optional<Eigen::Matrix3d> torso_frame(const Eigen::Vector3d& left_shoulder,
                                           const Eigen::Vector3d& right_shoulder,
                                           const Eigen::Vector3d& neck,
                                           const Eigen::Vector3d& mid_hip);

// Angles of one arm from positions in the torso frame. previous_elbow_yaw is used when the elbow
// is straighter than straight_tolerance_rad. Nullopt for degenerate input (coincident points,
// non-finite values).
std::optional<ArmAngles> arm_angles(Side side, const Eigen::Vector3d& shoulder,
                                    const Eigen::Vector3d& elbow, const Eigen::Vector3d& hand,
                                    double previous_elbow_yaw = 0.0,
                                    double straight_tolerance_rad = 0.05);

}  // namespace mimic::retargeter
