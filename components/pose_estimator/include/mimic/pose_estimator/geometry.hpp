#pragma once
// Pinhole camera geometry shared by the pose estimator and the virtual RGB-D camera.
//
// Camera (optical) frame: x right, y down, z forward along the optical axis, metres. Pixel
// coordinates: integer values are pixel centres (OpenPose's convention), u to the right, v down.
// Operator frame: x forward (out of the operator's chest), y left, z up (docs/topics.md, MVN).
#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::pose_estimator {

struct Intrinsics {
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
  int width = 640;
  int height = 480;
};

// The camera-frame point seen at pixel (u, v) with optical-axis depth z_m (not ray length).
inline Eigen::Vector3d deproject(const Intrinsics& k, double u, double v, double z_m) {
  return {(u - k.cx) / k.fx * z_m, (v - k.cy) / k.fy * z_m, z_m};
}

// Pixel of a camera-frame point; nullopt when it is not in front of the camera.
inline std::optional<Eigen::Vector2d> project(const Intrinsics& k, const Eigen::Vector3d& p) {
  if (!(p.z() > 1e-6)) return std::nullopt;
  return Eigen::Vector2d(k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
}

// Camera pose in the operator frame (the extrinsic), as a config section:
//   position_m: [x, y, z]            camera centre in the operator frame
//   look_at_m: [x, y, z]             a point on the optical axis (operator z is "up" in the image)
//   orientation_wxyz: [w, x, y, z]   used instead when look_at_m is empty: optical frame ->
//   operator
// The default is a camera 2.5 m in front of the operator at 1 m height, looking at the operator.
struct CameraPoseConfig {
  std::vector<double> position_m{2.5, 0.0, 1.0};
  std::vector<double> look_at_m{0.0, 0.0, 1.0};
  std::vector<double> orientation_wxyz{};
  template <class V>
  void visit(V& v) {
    v("position_m", position_m, "camera centre in the operator frame [x, y, z] (m)");
    v("look_at_m", look_at_m,
      "point the optical axis goes through [x, y, z] (m); empty: use orientation_wxyz");
    v("orientation_wxyz", orientation_wxyz,
      "camera optical frame orientation in the operator frame [w, x, y, z]");
  }
};

// Optical frame looking from `position` at `target`, with `up` pointing up in the image.
Expected<Eigen::Isometry3d> look_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target,
                                    const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

// The camera -> operator transform described by the config; an error names the bad key.
Expected<Eigen::Isometry3d> camera_pose(const CameraPoseConfig& cfg);

}  // namespace mimic::pose_estimator
