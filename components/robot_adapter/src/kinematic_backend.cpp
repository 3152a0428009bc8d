#include "mimic/robot_adapter/kinematic_backend.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mimic::robot_adapter {

void KinematicBackend::configure(const robot_model::RobotProfile& profile) {
  joints_ = profile.joints();
  if (joints_.empty()) throw std::runtime_error("robot " + profile.id() + " has no joints");
  const size_t n = joints_.size();
  state_.positions.assign(n, 0.0);
  state_.velocities.assign(n, 0.0);
  state_.efforts.assign(n, 0.0);
  cmd_.positions.assign(n, 0.0);
}

void KinematicBackend::activate(const std::vector<double>& q0) {
  if (q0.size() != joints_.size()) throw std::invalid_argument("activate: wrong joint count");
  for (size_t i = 0; i < q0.size(); ++i) state_.positions[i] = joints_[i].clamp(q0[i]);
  cmd_.positions = state_.positions;
  prev_setpoint_ = cmd_.positions;
  cmd_.base = {};
  std::fill(state_.velocities.begin(), state_.velocities.end(), 0.0);
  state_.base = {};
  state_.time_s = 0;
}

void KinematicBackend::write_command(const BackendCommand& cmd) {
  if (cmd.positions.size() != joints_.size())
    throw std::invalid_argument("write_command: wrong joint count");
  for (double q : cmd.positions) {
    if (!std::isfinite(q)) throw std::invalid_argument("write_command: non-finite setpoint");
  }
  prev_setpoint_ = cmd.hold ? cmd.positions : cmd_.positions;  // e-stop: no ramp, hold there
  cmd_ = cmd;
}

void KinematicBackend::advance(double dt) {
  if (!(dt > 0)) return;
  // Exact solution of tau x' = r - x over the cycle for the ramp r(t) = r0 + s t (r0 the previous
  // setpoint, s = (setpoint - r0) / dt): x(dt) = r(dt) - s tau + (x0 - r0 + s tau) e^(-dt / tau).
  const double tau = opt_.time_constant_s;
  const double decay = tau > 0 ? std::exp(-dt / tau) : 0.0;
  if (prev_setpoint_.size() != joints_.size()) prev_setpoint_ = cmd_.positions;
  for (size_t i = 0; i < joints_.size(); ++i) {
    const auto& j = joints_[i];
    const double target = j.clamp(cmd_.positions[i]);
    const double r0 = j.clamp(prev_setpoint_[i]);
    const double slope = (target - r0) / dt;
    const double x_end = target - slope * tau + (state_.positions[i] - r0 + slope * tau) * decay;
    const double vmax = j.velocity_radps * opt_.velocity_scale;
    const double step = std::clamp(x_end - state_.positions[i], -vmax * dt, vmax * dt);
    const double q = j.clamp(state_.positions[i] + step);
    state_.velocities[i] = (q - state_.positions[i]) / dt;
    state_.positions[i] = q;
  }
  prev_setpoint_ = cmd_.positions;
  integrate_base(state_.base, cmd_.base, dt);
  state_.time_s += dt;
}

void KinematicBackend::deactivate() {
  cmd_.positions = state_.positions;
  prev_setpoint_ = cmd_.positions;
  cmd_.base = {};
  std::fill(state_.velocities.begin(), state_.velocities.end(), 0.0);
}

}  // namespace mimic::robot_adapter
