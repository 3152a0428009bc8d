#pragma once
// The one interface every robot backend implements (a simulated robot or, later, a real one):
//
//   configure(profile)  build the model / open the robot; throws on failure
//   activate(q0)        start in posture q0 (the profile's neutral posture)
//   write_command(cmd)  joint position setpoints (already limited by the adapter) + base velocity
//   advance(dt)         let dt seconds of robot time pass (simulators integrate; a real robot's
//                       backend would wait for its next sensor cycle)
//   read_state()        measured joint positions, velocities, efforts and the base pose
//   deactivate()        hold still and release the robot
//   fault()             why the robot cannot be commanded now ("" = it can): a real robot's link
//                       (stale state, its controller gone); while it says so the adapter holds
//   counters()          the backend's own health counters
//
// Joint vectors are in the profile's joint order.
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mimic/robot_model/profile.hpp"

namespace mimic::robot_adapter {

// Planar base pose in the world (x forward, y left, yaw counter-clockwise), metres / rad.
struct BasePose {
  double x = 0, y = 0, yaw = 0;
};

// Commanded base velocity in the robot's own frame.
struct BaseVelocity {
  double forward_mps = 0, side_mps = 0, turn_radps = 0;
  bool zero() const { return forward_mps == 0 && side_mps == 0 && turn_radps == 0; }
};

struct BackendCommand {
  std::vector<double> positions;  // setpoints, rad (m for prismatic joints)
  BaseVelocity base;
  bool hold = false;  // the setpoints jumped to where the robot is (e-stop): stop there, do not
                      // interpolate from the previous setpoints or feed their velocity forward
};

struct BackendState {
  std::vector<double> positions;
  std::vector<double> velocities;
  std::vector<double> efforts;  // N m (kinematic backend: 0)
  BasePose base;
  double time_s = 0;  // robot time since activate
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual const char* name() const = 0;
  virtual void configure(const robot_model::RobotProfile& profile) = 0;
  virtual void activate(const std::vector<double>& q0) = 0;
  virtual void write_command(const BackendCommand& cmd) = 0;
  virtual void advance(double dt_s) = 0;
  virtual const BackendState& read_state() const = 0;
  virtual void deactivate() = 0;
  virtual std::string fault() const { return {}; }
  virtual std::vector<std::pair<std::string, uint64_t>> counters() const { return {}; }
};

// Integrates a base velocity (robot frame) into a planar world pose over dt.
inline void integrate_base(BasePose& p, const BaseVelocity& v, double dt) {
  // midpoint heading: exact for straight lines, second order for arcs
  const double yaw_mid = p.yaw + 0.5 * v.turn_radps * dt;
  p.x += (v.forward_mps * std::cos(yaw_mid) - v.side_mps * std::sin(yaw_mid)) * dt;
  p.y += (v.forward_mps * std::sin(yaw_mid) + v.side_mps * std::cos(yaw_mid)) * dt;
  p.yaw = std::remainder(p.yaw + v.turn_radps * dt, 2.0 * M_PI);
}
}  // namespace mimic::robot_adapter
