#include "mimic/retargeter/rotations.hpp"

#include <algorithm>
#include <cmath>

namespace mimic::retargeter {

Euler euler_xyz(const Eigen::Quaterniond& qin, double lock_tolerance) {
  Eigen::Quaterniond q = qin.normalized();
  const double q0 = q.w(), q1 = q.x(), q2 = q.y(), q3 = q.z();
  const double s = 2.0 * (q0 * q2 - q3 * q1);
  Euler e;
  if (std::abs(s) >= 1.0 - lock_tolerance) {
    e.gimbal_lock = true;
    e.y = std::copysign(M_PI / 2, s);
    e.x = 0.0;
    // R = Rz(z) Ry(+-90) Rx(x): only z -+ x is observable, from R01 = -sin(z -+ x), R11 = cos(z -+
    // x)
    const Eigen::Matrix3d r = q.toRotationMatrix();
    e.z = std::atan2(-r(0, 1), r(1, 1));
    return e;
  }
  e.x = std::atan2(2.0 * (q0 * q1 + q2 * q3), 1.0 - 2.0 * (q1 * q1 + q2 * q2));
  e.y = std::asin(std::clamp(s, -1.0, 1.0));
  e.z = std::atan2(2.0 * (q0 * q3 + q1 * q2), 1.0 - 2.0 * (q2 * q2 + q3 * q3));
  return e;
}

double heading_change(const Eigen::Quaterniond& from, const Eigen::Quaterniond& to) {
  const Eigen::Quaterniond r = relative_rotation(from, to);
  const double q0 = r.w(), q1 = r.x(), q2 = r.y(), q3 = r.z();
  return std::atan2(2.0 * (q0 * q3 + q1 * q2), 1.0 - 2.0 * (q2 * q2 + q3 * q3));
}

}  // namespace mimic::retargeter
