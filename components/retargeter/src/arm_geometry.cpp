#include "mimic/retargeter/arm_geometry.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace mimic::retargeter {
namespace {
constexpr double kMinSegmentM = 1e-4;
bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }
}  // namespace

std::optional<Eigen::Matrix3d> torso_frame(const Eigen::Vector3d& left_shoulder,
                                           const Eigen::Vector3d& right_shoulder,
                                           const Eigen::Vector3d& neck,
                                           const Eigen::Vector3d& mid_hip) {
  if (!finite(left_shoulder) || !finite(right_shoulder) || !finite(neck) || !finite(mid_hip))
    return std::nullopt;
  Eigen::Vector3d z = neck - mid_hip;
  Eigen::Vector3d y = left_shoulder - right_shoulder;
  if (z.norm() < kMinSegmentM || y.norm() < kMinSegmentM) return std::nullopt;
  z.normalize();
  y -= y.dot(z) * z;
  if (y.norm() < kMinSegmentM) return std::nullopt;
  y.normalize();
  Eigen::Matrix3d r;
  r.col(0) = y.cross(z);
  r.col(1) = y;
  r.col(2) = z;
  return r;
}

std::optional<ArmAngles> arm_angles(Side side, const Eigen::Vector3d& shoulder,
                                    const Eigen::Vector3d& elbow, const Eigen::Vector3d& hand,
                                    double previous_elbow_yaw, double straight_tolerance_rad) {
  if (!finite(shoulder) || !finite(elbow) || !finite(hand)) return std::nullopt;
  Eigen::Vector3d upper = elbow - shoulder;
  Eigen::Vector3d fore = hand - elbow;
  const double d_upper = upper.norm(), d_fore = fore.norm();
  if (d_upper < kMinSegmentM || d_fore < kMinSegmentM) return std::nullopt;
  const double sign = side == Side::left ? 1.0 : -1.0;
  // The right arm is computed as the mirrored left arm.
  upper.y() *= sign;
  fore.y() *= sign;
  const Eigen::Vector3d u = upper / d_upper;
  ArmAngles a;
  a.shoulder_roll = std::asin(std::clamp(u.y(), -1.0, 1.0));
  a.shoulder_pitch = std::atan2(-u.z(), u.x());
  // Cosine rule (seed 002): d_arm^2 = d_upper^2 + d_fore^2 - 2 d_upper d_fore cos(theta_4).
  const double d_arm = (upper + fore).norm();
  const double cos4 = std::clamp(
      (d_upper * d_upper + d_fore * d_fore - d_arm * d_arm) / (2 * d_upper * d_fore), -1.0, 1.0);
  const double theta4 = std::acos(cos4);
  a.elbow_roll = theta4 - M_PI;  // left arm: theta_4 - 180 deg (Table 2)
  // Forearm in the upper-arm frame after shoulder pitch and roll: f = Rx(yaw) Rz(roll) e_x.
  const Eigen::Matrix3d r_shoulder =
      (Eigen::AngleAxisd(a.shoulder_pitch, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(a.shoulder_roll, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  const Eigen::Vector3d f = r_shoulder.transpose() * (fore / d_fore);
  if (M_PI - theta4 < straight_tolerance_rad) {
    a.elbow_yaw = sign * previous_elbow_yaw;
    a.elbow_yaw_defined = false;
  } else {
    // sin(roll) < 0 for the left arm: f_y = sin(roll) cos(yaw), f_z = sin(roll) sin(yaw)
    a.elbow_yaw = std::atan2(-f.z(), -f.y());
  }
  if (side == Side::right) {
    a.shoulder_roll = -a.shoulder_roll;
    a.elbow_yaw = -a.elbow_yaw;
    a.elbow_roll = -a.elbow_roll;
  }
  return a;
}

}  // namespace mimic::retargeter
