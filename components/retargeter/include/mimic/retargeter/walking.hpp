#pragma once
// Walking commands (seed 001 eqs. 3-7): the operator's pelvis displacement, rotated into the
// direction the body faces, gives forward and side velocities; the change of chest heading gives
// the turn. Seed 001 scales velocities x40 and the per-10-ms heading change x20 into the NAO walk
// engine's normalised [-1, 1] inputs and zeroes values under a minimum-movement threshold; mimic
// does the same, then converts normalised values to m/s and rad/s with the robot's walk speeds.
// Gamepad mode drives the same command from the sticks (seed 002).
#include <Eigen/Geometry>
#include <array>
#include <cstdint>

#include "mimic/retargeter/mapping.hpp"

namespace mimic::retargeter {

struct Walk {
  double forward_mps = 0, side_mps = 0, turn_radps = 0;
  bool moving() const { return forward_mps != 0 || side_mps != 0 || turn_radps != 0; }
};

class WalkFromBody {
 public:
  explicit WalkFromBody(WalkParams p) : p_(p) {}
  // One body sample: stamp, pelvis position, chest (or pelvis) orientation, operator frame.
  Walk update(int64_t stamp_ns, const Eigen::Vector3d& pelvis, const Eigen::Quaterniond& chest);
  void reset();
  // Keeps the robot within area_radius_m of where this walk started (full-body mode, seed 002's
  // "movement in a limited area"): velocity components that would leave the area are zeroed.
  Walk limit_to_area(const Walk& w, double dt_s);
  const Eigen::Vector3d& odometry() const { return odom_; }  // x, y, heading of the commanded walk

 private:
  struct Sample {
    int64_t t_ns;
    Eigen::Vector3d p;
    Eigen::Quaterniond q;
  };
  WalkParams p_;
  std::array<Sample, 1024> ring_{};
  size_t head_ = 0, count_ = 0;
  Eigen::Vector3d odom_ = Eigen::Vector3d::Zero();
};

// Sticks (SDL convention: up and left are negative) -> walk, with a dead zone.
Walk walk_from_sticks(const WalkParams& p, float left_x, float left_y, float right_x);

}  // namespace mimic::retargeter
