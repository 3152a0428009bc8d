#include "mimic/robot_model/motion_limits.hpp"

#include <algorithm>
#include <cmath>

namespace mimic::robot_model {

double braking_speed(double distance, double a_max, double dt) {
  if (distance <= 0) return 0;
  const double adt = a_max * dt;
  return -adt + std::sqrt(adt * adt + 2.0 * a_max * distance);
}

double approach_velocity(double q, double p_goal, double v_goal, double a_max, double dt,
                         double brake_scale) {
  const double e = p_goal - (q + v_goal * dt);
  const double b = std::max(braking_speed(std::fabs(e), a_max, dt) * brake_scale,
                            std::min(std::fabs(e) / dt, a_max * dt));
  return v_goal + std::clamp(e / dt, -b, b);
}

double stopping_offset(double v, double a_max) {
  return a_max > 0 ? v * std::fabs(v) / (2.0 * a_max) : 0.0;
}

}  // namespace mimic::robot_model
