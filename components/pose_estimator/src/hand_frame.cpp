#include "mimic/pose_estimator/hand_frame.hpp"

namespace mimic::pose_estimator {

std::optional<Eigen::Matrix3d> palm_frame(const HandPoints& p, const HandPresent& present,
                                          Hand hand) {
  for (int i : {0, 5, 9, 13, 17}) {
    if (!present[static_cast<size_t>(i)]) return std::nullopt;
  }
  static constexpr int kTriangles[4][3] = {{1, 17, 5}, {1, 17, 9}, {0, 13, 5}, {0, 9, 2}};
  Eigen::Vector3d k_sum = Eigen::Vector3d::Zero();
  int used = 0;
  for (const auto& t : kTriangles) {
    const auto i = static_cast<size_t>(t[0]), j = static_cast<size_t>(t[1]),
               k = static_cast<size_t>(t[2]);
    if (!present[i] || !present[j] || !present[k]) continue;
    k_sum += (p[j] - p[i]).cross(p[k] - p[i]);
    ++used;
  }
  if (used < 2) return std::nullopt;
  const Eigen::Vector3d mcp_mean = (p[5] + p[9] + p[13] + p[17]) / 4.0;
  Eigen::Vector3d x = mcp_mean - p[0];
  Eigen::Vector3d z = k_sum / used;
  // degenerate: a palm shorter than 5 mm, or a normal from (near) collinear points
  if (!(x.norm() > 5e-3) || !(z.norm() > 1e-6) || !x.allFinite() || !z.allFinite())
    return std::nullopt;
  z.normalize();
  if (hand == Hand::right) z = -z;
  Eigen::Vector3d y = z.cross(x);
  if (!(y.norm() > 1e-3 * x.norm())) return std::nullopt;  // palm direction along the normal
  y.normalize();
  x = y.cross(z);  // unit: y and z are orthonormal
  Eigen::Matrix3d m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = z;
  return m;
}

}  // namespace mimic::pose_estimator
