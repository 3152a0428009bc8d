#include "mimic/pose_estimator/geometry.hpp"

#include <cmath>

namespace mimic::pose_estimator {

Expected<Eigen::Isometry3d> look_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target,
                                    const Eigen::Vector3d& up) {
  const Eigen::Vector3d forward = target - position;
  if (!forward.allFinite() || forward.norm() < 1e-9) return fail("look_at: target equals position");
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d right = z.cross(up);
  if (right.norm() < 1e-9) return fail("look_at: viewing direction is parallel to 'up'");
  const Eigen::Vector3d x = right.normalized();
  const Eigen::Vector3d y = z.cross(x);  // image down
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = position;
  return t;
}

Expected<Eigen::Isometry3d> camera_pose(const CameraPoseConfig& cfg) {
  auto finite = [](const std::vector<double>& v) {
    for (double x : v) {
      if (!std::isfinite(x)) return false;
    }
    return true;
  };
  if (cfg.position_m.size() != 3 || !finite(cfg.position_m))
    return fail("position_m: needs 3 finite values");
  const Eigen::Vector3d p(cfg.position_m[0], cfg.position_m[1], cfg.position_m[2]);
  if (!cfg.look_at_m.empty()) {
    if (cfg.look_at_m.size() != 3 || !finite(cfg.look_at_m))
      return fail("look_at_m: needs 3 finite values (or none)");
    auto t = look_at(p, Eigen::Vector3d(cfg.look_at_m[0], cfg.look_at_m[1], cfg.look_at_m[2]));
    if (!t) return fail("look_at_m: " + t.error().message);
    return t;
  }
  if (cfg.orientation_wxyz.size() != 4 || !finite(cfg.orientation_wxyz)) {
    return fail("orientation_wxyz: needs 4 finite values when look_at_m is empty");
  }
  Eigen::Quaterniond q(cfg.orientation_wxyz[0], cfg.orientation_wxyz[1], cfg.orientation_wxyz[2],
                       cfg.orientation_wxyz[3]);
  if (q.norm() < 1e-6) return fail("orientation_wxyz: zero quaternion");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = q.normalized().toRotationMatrix();
  t.translation() = p;
  return t;
}

}  // namespace mimic::pose_estimator
