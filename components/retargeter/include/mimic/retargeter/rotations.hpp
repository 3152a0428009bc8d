#pragma once
// Rotation maths of the analytic mappings (seed 000 eq. 1, seed 001 eqs. 1-2, 7).
#include <Eigen/Geometry>

namespace mimic::retargeter {

// Rotation of segment b relative to segment a ("Qrot_b / Qrot_a"): b's orientation expressed in
// a's frame, q_a^-1 * q_b. Independent of where the operator stands or faces.
inline Eigen::Quaterniond relative_rotation(const Eigen::Quaterniond& a,
                                            const Eigen::Quaterniond& b) {
  return (a.conjugate() * b).normalized();
}

struct Euler {
  double x = 0;              // roll, about x
  double y = 0;              // pitch, about y
  double z = 0;              // yaw, about z
  bool gimbal_lock = false;  // |pitch| within the lock tolerance of 90 deg
};

// Euler angles (seed 001 eq. 2: q = R_z(z) R_y(y) R_x(x), q0 = w) with a defined answer in the
// gimbal-lock region: when |2(q0 q2 - q3 q1)| >= 1 - lock_tolerance, x and z are not separable;
// the whole rotation about the vertical axis is then given to z and x is 0, so the output stays
// finite and continuous in z instead of jumping between x and z.
Euler euler_xyz(const Eigen::Quaterniond& q, double lock_tolerance = 1e-6);

// Change of heading about the vertical axis between two orientations (seed 001 eq. 7).
double heading_change(const Eigen::Quaterniond& from, const Eigen::Quaterniond& to);

}  // namespace mimic::retargeter
