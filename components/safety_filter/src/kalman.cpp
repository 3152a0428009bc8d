#include "mimic/safety_filter/kalman.hpp"

#include <Eigen/Cholesky>
#include <algorithm>

namespace mimic::safety_filter {

Eigen::Matrix3d min_jerk_transition(double dt) {
  Eigen::Matrix3d A;
  A << 1, dt, 0.5 * dt * dt, 0, 1, dt, 0, 0, 1;
  return A;
}

int project_onto_box(Eigen::Vector3d& x, const Eigen::Matrix3d& P, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi) {
  // active[i]: 0 free, -1 at lo, +1 at hi
  int active[3] = {0, 0, 0};
  int n_active = 0;
  for (int i = 0; i < 3; ++i) {
    if (x[i] < lo[i])
      active[i] = -1, ++n_active;
    else if (x[i] > hi[i])
      active[i] = 1, ++n_active;
  }
  if (n_active == 0) return 0;
  const Eigen::Vector3d x0 = x;
  for (int iter = 0; iter < 3; ++iter) {
    // D selects the active states; d their bounds. D P D^T is the active principal submatrix.
    int idx[3];
    double d[3];
    int m = 0;
    for (int i = 0; i < 3; ++i) {
      if (active[i] != 0) {
        idx[m] = i;
        d[m] = active[i] < 0 ? lo[i] : hi[i];
        ++m;
      }
    }
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3> S(m, m);
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> r(m);
    for (int a = 0; a < m; ++a) {
      r[a] = x0[idx[a]] - d[a];
      for (int b = 0; b < m; ++b) S(a, b) = P(idx[a], idx[b]);
    }
    const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> lambda = S.ldlt().solve(r);
    Eigen::Vector3d corr = Eigen::Vector3d::Zero();
    for (int a = 0; a < m; ++a) corr += P.col(idx[a]) * lambda[a];
    x = x0 - corr;
    for (int a = 0; a < m; ++a) x[idx[a]] = d[a];  // exactly on the bound (rounding)
    bool grew = false;
    for (int i = 0; i < 3; ++i) {
      if (active[i] != 0) continue;
      if (x[i] < lo[i])
        active[i] = -1, grew = true, ++n_active;
      else if (x[i] > hi[i])
        active[i] = 1, grew = true, ++n_active;
    }
    if (!grew) break;
  }
  // Safety net for an ill-conditioned P: the bounds hold whatever happened above.
  for (int i = 0; i < 3; ++i) x[i] = std::clamp(x[i], lo[i], hi[i]);
  return n_active;
}

void MinJerkKalman::reset(double y) {
  x_ << y, 0, 0;
  P_.setZero();
  P_(0, 0) = params_.measurement_var;
  P_(1, 1) = params_.initial_velocity_var;
  P_(2, 2) = params_.initial_accel_var;
  if (params_.constrained) project_onto_box(x_, P_, bounds_.lo, bounds_.hi);
  initialized_ = true;
}

bool MinJerkKalman::step(double y, double dt) {
  if (!initialized_) {
    reset(y);
    return false;
  }
  // predict
  const Eigen::Matrix3d A = min_jerk_transition(dt);
  x_ = A * x_;
  P_ = A * P_ * A.transpose();
  P_(2, 2) += params_.process_noise * dt;
  // update (scalar innovation)
  const double s = P_(0, 0) + params_.measurement_var;
  const Eigen::Vector3d K = P_.col(0) / s;
  x_ += K * (y - x_[0]);
  const Eigen::RowVector3d row0 = P_.row(0);
  P_ -= K * row0;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  if (!params_.constrained) return false;
  return project_onto_box(x_, P_, bounds_.lo, bounds_.hi) > 0;
}

Eigen::Vector3d MinJerkKalman::predicted(double tau) const {
  if (tau <= 0) return x_;
  Eigen::Vector3d p = min_jerk_transition(tau) * x_;
  for (int i = 0; i < 3; ++i) p[i] = std::clamp(p[i], bounds_.lo[i], bounds_.hi[i]);
  return p;
}

}  // namespace mimic::safety_filter
