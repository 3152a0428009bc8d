#pragma once
// The kinematic backend: no physics. Each joint follows its setpoint as a first-order lag with
// time constant tau, its speed capped by the profile's velocity limit, its position by the URDF
// limits, its velocity change per cycle by the acceleration limit (as the logic limits the
// setpoint). The base pose integrates the commanded base velocity. Fast and deterministic: for
// tests. Within a cycle the setpoint moves linearly from the previous one to the new one (as the
// MuJoCo servos see it), and the lag is solved exactly for that ramp, so the motion does not depend
// on how the time is cut into cycles (a late cycle and the early one after it give the same
// trajectory as two regular ones).
#include "mimic/robot_adapter/backend.hpp"

namespace mimic::robot_adapter {

struct KinematicOptions {
  double time_constant_s = 0.02;   // 0 = reach the setpoint at once (still velocity-limited)
  double velocity_scale = 1.0;     // fraction of the profile's velocity limits
  bool limit_acceleration = true;  // false: the pure lag (tests of the lag itself)
};

class KinematicBackend final : public Backend {
 public:
  explicit KinematicBackend(KinematicOptions o = {}) : opt_(o) {}
  const char* name() const override { return "kinematic"; }
  void configure(const robot_model::RobotProfile& profile) override;
  void activate(const std::vector<double>& q0) override;
  void write_command(const BackendCommand& cmd) override;
  void advance(double dt_s) override;
  const BackendState& read_state() const override { return state_; }
  void deactivate() override;

 private:
  KinematicOptions opt_;
  std::vector<robot_model::JointInfo> joints_;
  BackendCommand cmd_;
  std::vector<double> prev_setpoint_;  // the setpoint at the start of the cycle
  double hold_until_s_ = -1;           // robot time until which an e-stop hold stops unlimited
  double dt_prev_ = 0.01;              // the previous cycle's dt
  BackendState state_;
};

}  // namespace mimic::robot_adapter
