#pragma once
// Constrained-state Kalman filter with the minimum-jerk model of seed 004, for one joint.
//
// State x = [angle, angular velocity, angular acceleration]; eq. 2:
//   x_k = A(dt) x_{k-1} + w_k,  A = [1 dt dt^2/2; 0 1 dt; 0 0 1],  w_k ~ N(0, diag(0, 0, Q))
//   y_k = C x_k + v_k,          C = [1 0 0],                       v_k ~ N(0, R)
// Run in the predict/update ("textbook") form with the actual interval between targets:
//   predict: x = A x,  P = A P A^T + diag(0, 0, q dt)
//   update:  K = P C^T (C P C^T + R)^-1,  x = x + K (y - C x),  P = (I - K C) P
// Eq. 3 of the paper is the one-step predictor form of the same filter: its x_k equals A x_{k|k}
// here (tests/safety_filter checks this against a literal eq. 3 implementation).
// The constrained estimate (eqs. 4-5) projects the a-posteriori estimate onto the box
// lo <= x <= hi in the metric of P^-1, with the violated bounds as the active set D:
//   x = x - P D^T (D P D^T)^-1 (D x - d)
// repeated while the projection makes another bound active; the projected state is kept.
#include <Eigen/Core>

namespace mimic::safety_filter {

struct KalmanBounds {
  Eigen::Vector3d lo{-1e9, -1e9, -1e9};  // angle, velocity, acceleration
  Eigen::Vector3d hi{1e9, 1e9, 1e9};
};

struct KalmanParams {
  double measurement_var = 1e-4;  // R
  double process_noise = 1e5;     // q: Q = q dt on the acceleration state
  double initial_velocity_var = 1.0;
  double initial_accel_var = 100.0;
  bool constrained = true;
};

// Transition matrix A(dt) of eq. 2.
Eigen::Matrix3d min_jerk_transition(double dt);

// Eq. 5 with an active set grown until no bound is violated. Returns the number of active
// bounds (0 = x was inside). P must be symmetric positive definite.
int project_onto_box(Eigen::Vector3d& x, const Eigen::Matrix3d& P, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi);

class MinJerkKalman {
 public:
  MinJerkKalman() = default;
  MinJerkKalman(const KalmanParams& p, const KalmanBounds& b) : params_(p), bounds_(b) {}

  // Starts at angle y, at rest (the initial estimate is projected onto the bounds too).
  void reset(double y);
  // One target: predict over dt (> 0), update with y, project. Returns true if a bound was active.
  bool step(double y, double dt);
  bool initialized() const { return initialized_; }
  // Forgets the estimate: the next step() starts again with reset(y).
  void clear() { initialized_ = false; }

  const Eigen::Vector3d& state() const { return x_; }
  const Eigen::Matrix3d& covariance() const { return P_; }
  // The estimate extrapolated tau seconds ahead (A(tau) x), clipped into the bounds.
  Eigen::Vector3d predicted(double tau) const;
  const KalmanBounds& bounds() const { return bounds_; }

 private:
  KalmanParams params_;
  KalmanBounds bounds_;
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d P_ = Eigen::Matrix3d::Identity();
  bool initialized_ = false;
};

}  // namespace mimic::safety_filter
