#pragma once
// Real recorded human motion (CMU 01_01 from Debian's assimp-testmodels, the file tests/mvn_gateway
// and tools/replay use) turned into NAO joint-angle trajectories: head yaw/pitch from the head's
// rotation relative to the thorax, shoulder pitch/roll from the upper-arm direction in the thorax
// frame, elbow roll from the angle between upper arm and forearm. Angles are unwrapped over time
// and clipped into the profile's limits, as a retargeter would.
#include <Eigen/Geometry>

#include <cmath>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/motion/body_model.hpp"
#include "mimic/motion/bvh.hpp"
#include "mimic/robot_model/profile.hpp"

namespace mimic::test {

inline const char* kCmuBvh = "/usr/share/assimp/models/BVH/01_01.bvh";

struct JointTrajectory {
  double rate_hz = 0;
  std::vector<std::string> names;
  std::vector<std::vector<double>> samples;  // [sample][joint]
  std::vector<double> column(size_t j) const {
    std::vector<double> c;
    c.reserve(samples.size());
    for (const auto& s : samples) c.push_back(s[j]);
    return c;
  }
};

// Every `decimate`-th frame of the 120 fps recording (4 -> 30 Hz, seed 004's Kinect rate).
inline Expected<JointTrajectory> recorded_nao_trajectory(const robot_model::RobotProfile& nao,
                                                         int decimate = 4) {
  auto bvh = motion::Bvh::load(kCmuBvh);
  if (!bvh) return fail(bvh.error().message);
  const char* needed[] = {"Spine1",   "Head",     "LeftArm",      "LeftForeArm",
                          "LeftHand", "RightArm", "RightForeArm", "RightHand"};
  int id[8];
  for (int k = 0; k < 8; ++k) {
    id[k] = bvh->index(needed[k]);
    if (id[k] < 0) return fail(std::string("BVH lacks joint ") + needed[k]);
  }
  JointTrajectory t;
  t.rate_hz = 1.0 / (bvh->frame_time_s() * decimate);
  t.names = {"HeadYaw",    "HeadPitch",      "LShoulderPitch", "LShoulderRoll",
             "LElbowRoll", "RShoulderPitch", "RShoulderRoll",  "RElbowRoll"};
  std::vector<double> prev;
  for (size_t f = 0; f < bvh->frame_count(); f += static_cast<size_t>(decimate)) {
    const auto pose = bvh->pose(f);
    auto op = [&](int k) { return motion::operator_pose(pose.world[static_cast<size_t>(id[k])]); };
    const auto thorax = op(0), head = op(1);
    const Eigen::Matrix3d Rt = thorax.orientation.toRotationMatrix();
    const Eigen::Matrix3d Rh = Rt.transpose() * head.orientation.toRotationMatrix();
    std::vector<double> q;
    q.push_back(std::atan2(Rh(1, 0), Rh(0, 0)));
    q.push_back(std::asin(std::clamp(-Rh(2, 0), -1.0, 1.0)));
    for (int side = 0; side < 2; ++side) {
      const auto sh = op(2 + 3 * side), el = op(3 + 3 * side), wr = op(4 + 3 * side);
      const Eigen::Vector3d u = Rt.transpose() * (el.position_m - sh.position_m);
      const Eigen::Vector3d fa = Rt.transpose() * (wr.position_m - el.position_m);
      q.push_back(std::atan2(-u.z(), u.x()));
      q.push_back(std::atan2(u.y(), std::hypot(u.x(), u.z())));
      const double flex = std::acos(std::clamp(u.dot(fa) / (u.norm() * fa.norm()), -1.0, 1.0));
      q.push_back(side == 0 ? -flex : flex);
    }
    if (!prev.empty()) {
      for (size_t j = 0; j < q.size(); ++j) {
        while (q[j] - prev[j] > M_PI) q[j] -= 2 * M_PI;
        while (q[j] - prev[j] < -M_PI) q[j] += 2 * M_PI;
      }
    }
    prev = q;
    t.samples.push_back(q);
  }
  for (auto& s : t.samples) {
    for (size_t j = 0; j < s.size(); ++j) s[j] = nao.joints()[*nao.index(t.names[j])].clamp(s[j]);
  }
  return t;
}

}  // namespace mimic::test
