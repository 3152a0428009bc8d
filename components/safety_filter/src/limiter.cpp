#include "mimic/safety_filter/limiter.hpp"

#include <algorithm>
#include <cmath>

#include "mimic/robot_model/motion_limits.hpp"

namespace mimic::safety_filter {
namespace {

constexpr double kTol = 1e-12;

struct Interval {
  double lo, hi;
};

// Intersects i with [lo, hi] if the result is not empty (within rounding); false otherwise.
bool narrow(Interval& i, double lo, double hi) {
  const double a = std::max(i.lo, lo);
  const double b = std::min(i.hi, hi);
  if (a > b + kTol) return false;
  if (a > b) {
    i.lo = i.hi = 0.5 * (a + b);
  } else {
    i.lo = a;
    i.hi = b;
  }
  return true;
}

}  // namespace

double window(const JointLimits& lim, const LimiterInput& in) {
  const double vm = std::isfinite(in.v_meas) ? std::min(std::fabs(in.v_meas), lim.v_max) : 0.0;
  return lim.v_max * (in.period + std::clamp(in.meas_age, 0.0, in.period)) + vm * in.loop_delay;
}

uint8_t limit_step(const JointLimits& lim, const LimiterInput& in, LimiterState& s) {
  const double dt = in.dt;
  const double a = lim.a_max;
  const double vmax = lim.v_max;
  uint8_t flags = 0;

  // Desired velocity: move with the goal, and close the remaining gap no faster than we can stop
  // (relative to the goal) at it; a gap small enough to close in one step at a_max is closed.
  const double vmax_soft = vmax * in.speed_scale;
  const double v_goal = std::clamp(in.v_des, -vmax_soft, vmax_soft);
  const double v_target =
      std::clamp(robot_model::approach_velocity(s.q, in.p_des, v_goal, a, dt, in.speed_scale),
                 -vmax_soft, vmax_soft);
  const double q_target = s.q + v_target * dt;
  const bool shaped = std::fabs(q_target - in.p_des) > 1e-9;

  // The feasible set, in velocity space: v = (q - q_p) / dt.
  Interval v{-1e300, 1e300};
  bool override_ = false;
  // 1. position (always satisfiable on its own), 2. velocity, 3. acceleration, 4. braking towards
  // the position limits: the hard constraints (consistent along any trajectory that obeyed them)
  narrow(v, (lim.lower - s.q) / dt, (lim.upper - s.q) / dt);
  if (!narrow(v, -vmax, vmax)) override_ = true;
  // The velocity change between two steps of unequal length (a burst of targets makes short ones,
  // the fixed-rate ticks longer ones) as finite differences over the stamps see it: each step's
  // velocity belongs to its midpoint, so two steps' velocities are (dt_prev + dt) / 2 apart. (With
  // a * dt alone, a long step after short ones changed the velocity by up to ~1.3 a_max.)
  const double dv = a * (s.dt > 0 ? 0.5 * (s.dt + dt) : dt);
  if (!override_ && !narrow(v, s.v - dv, s.v + dv)) override_ = true;
  // Braking toward the position limits: the bound assumes the next steps as long as this one; after
  // short steps a long one may not shed enough, so when the bound cannot be met the command brakes
  // as hard as the acceleration limit allows (the position limit itself is constraint 1, never
  // given up).
  if (!override_) {
    const double b_lo = -braking_speed(s.q - lim.lower, a, dt),
                 b_hi = braking_speed(lim.upper - s.q, a, dt);
    if (b_hi < v.lo)
      v.hi = v.lo;
    else if (b_lo > v.hi)
      v.lo = v.hi;
    else
      narrow(v, b_lo, b_hi);
  }
  // 5. the measured window, soft: relative to the robot (moving at v_m), approach the window's
  // edges no faster than the command can stop at them, and come back at most that fast from beyond
  // them. When that conflicts with the hard constraints (the robot stopped short, or lags more than
  // the window allows), the command brakes at a_max toward the window: it never snaps.
  const double vm = std::isfinite(in.v_meas) ? std::clamp(in.v_meas, -vmax, vmax) : 0.0;
  const double w = window(lim, in);
  const auto toward = [&](double d) {
    return d >= 0 ? braking_speed(d, a, dt) : -braking_speed(-d, a, dt);
  };
  const double w_hi = vm + toward(in.q_meas + w - s.q);
  const double w_lo = vm - toward(s.q - (in.q_meas - w));
  bool windowed = false;
  if (!override_) {
    if (w_hi < v.lo) {
      v.hi = v.lo;  // brake as hard as allowed
      windowed = true;
    } else if (w_lo > v.hi) {
      v.lo = v.hi;
      windowed = true;
    } else {
      const double lo = std::max(v.lo, w_lo), hi = std::min(v.hi, w_hi);
      windowed = v_target < lo || v_target > hi;
      v.lo = lo;
      v.hi = hi;
    }
  }
  // 6. the goal range, soft, below 5: brake in time to stop within goal_tol of the recent targets'
  // range
  if (!override_ && in.goal_hi >= in.goal_lo && in.goal_hi < 1e299) {
    const double g_hi = toward(in.goal_hi + in.goal_tol - s.q);
    const double g_lo = -toward(s.q - (in.goal_lo - in.goal_tol));
    const double before = std::clamp(v_target, v.lo, v.hi);
    if (g_hi < v.lo) {
      v.hi = v.lo;
    } else if (g_lo > v.hi) {
      v.lo = v.hi;
    } else {
      v.lo = std::max(v.lo, g_lo);
      v.hi = std::min(v.hi, g_hi);
    }
    if (std::fabs(std::clamp(v_target, v.lo, v.hi) - before) > 1e-12) flags |= kLimitGoal;
  }
  if (override_) flags |= kLimitOverride;
  const double v_new = std::clamp(v_target, v.lo, v.hi);
  double q_new = s.q + v_new * dt;
  q_new = std::clamp(q_new, lim.lower, lim.upper);  // rounding

  if ((std::fabs(q_new - in.p_des) > 1e-9 || shaped) && !(flags & kLimitGoal)) {
    const double e_des = in.p_des - s.q;
    const bool pos = in.p_des < lim.lower - 1e-9 || in.p_des > lim.upper + 1e-9;
    const bool vel = std::fabs(e_des) > vmax * dt + 1e-9 || windowed;
    if (pos) flags |= kLimitPosition;
    if (vel) flags |= kLimitVelocity;
    if (!pos && !vel) flags |= kLimitAcceleration;
  }

  const double v_actual = (q_new - s.q) / dt;
  s.q = q_new;
  s.v = std::clamp(v_actual, -vmax, vmax);
  s.dt = dt;
  return flags;
}

}  // namespace mimic::safety_filter
