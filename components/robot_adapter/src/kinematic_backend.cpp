#include "mimic/robot_adapter/kinematic_backend.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mimic::robot_adapter {
namespace {
// After an e-stop hold the joints stop on the lag alone (no acceleration limit) this long:
// ~12 time constants, and the window within which `mimic monitor` counts a stop at an engage
// as the stop (not as a violation).
constexpr double kHoldStopS = 0.25;
}  // namespace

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
  hold_until_s_ = -1;
  dt_prev_ = 0.01;
}

void KinematicBackend::write_command(const BackendCommand& cmd) {
  if (cmd.positions.size() != joints_.size())
    throw std::invalid_argument("write_command: wrong joint count");
  for (double q : cmd.positions) {
    if (!std::isfinite(q)) throw std::invalid_argument("write_command: non-finite setpoint");
  }
  prev_setpoint_ = cmd.hold ? cmd.positions : cmd_.positions;  // e-stop: no ramp, hold there
  if (cmd.hold) hold_until_s_ = state_.time_s + kHoldStopS;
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
    double v = (x_end - state_.positions[i]) / dt;
    // The lag of a setpoint whose steps are acceleration-limited is not itself within the limit
    // when the intervals vary and the acceleration reverses (up to ~1.3x over the monitor's
    // windows): the step's velocity change is limited as the logic limits the setpoint's, except
    // while it stops at an e-stop hold (kHoldStopS: the lag settles there, as before).
    if (opt_.limit_acceleration && state_.time_s >= hold_until_s_ && j.acceleration_radps2 > 0) {
      const double dv = j.acceleration_radps2 * 0.5 * (dt_prev_ + dt);
      v = std::clamp(v, state_.velocities[i] - dv, state_.velocities[i] + dv);
    }
    v = std::clamp(v, -vmax, vmax);
    const double q = j.clamp(state_.positions[i] + v * dt);
    state_.velocities[i] = (q - state_.positions[i]) / dt;
    state_.positions[i] = q;
  }
  prev_setpoint_ = cmd_.positions;
  dt_prev_ = dt;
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
