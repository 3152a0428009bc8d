#pragma once
// Discrete-time kinematics of a joint that may move at most v_max and accelerate at most a_max,
// commanded every dt: shared by the safety filter's limiter and the robot adapter's setpoint
// follower (docs/safety.md, "Hard limits" and "The robot adapter"). Pure functions, no state.

namespace mimic::robot_model {

// Discrete braking bound: the largest speed v with v^2 / (2 a_max) + v dt <= distance, i.e. the
// fastest a joint may move toward a point `distance` away and still stop there at a_max (0 when
// distance <= 0).
double braking_speed(double distance, double a_max, double dt);

// The velocity (unbounded by v_max: the caller clamps) that moves from q toward a goal at p_goal
// moving at v_goal: it moves with the goal and closes the remaining gap e = p_goal - (q + v_goal
// dt) no faster than it can stop, relative to the goal, at it:
//   v = v_goal + clamp(e / dt, -b(|e|), b(|e|)),  b(e) = max(s * braking_speed(e), min(e / dt, a
//   dt))
// (s = brake_scale slows the approach, e.g. the safe-posture move). A far or stationary goal is
// reached without overshoot; a gap small enough to close in one step at a_max is closed; a goal
// that moves smoothly is passed through unchanged.
double approach_velocity(double q, double p_goal, double v_goal, double a_max, double dt,
                         double brake_scale = 1.0);

// Where a joint at velocity v stops when it brakes at a_max: the distance v |v| / (2 a_max),
// signed.
double stopping_offset(double v, double a_max);

}  // namespace mimic::robot_model
