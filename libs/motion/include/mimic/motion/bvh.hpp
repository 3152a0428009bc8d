#pragma once
// BVH motion files (e.g. the CMU recordings in Debian's assimp-testmodels): parsing and forward
// kinematics. Pure logic, no DDS.
#include <Eigen/Geometry>

#include <string>
#include <string_view>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::motion {

enum class Channel { x_position, y_position, z_position, x_rotation, y_rotation, z_rotation };

struct BvhJoint {
  std::string name;
  int parent = -1;           // index in Bvh::joints(), -1 for the root
  Eigen::Vector3d offset_m;  // from the parent joint, metres, in the parent's frame
  std::vector<Channel> channels;
  size_t first_channel = 0;  // index of this joint's first value in a frame
  bool end_site = false;     // an "End Site": no channels, a leaf position only
};

// World transform of every joint for one frame: metres, in the BVH world frame (CMU: Y up).
struct BvhPose {
  std::vector<Eigen::Isometry3d> world;  // indexed like Bvh::joints()
};

class Bvh {
 public:
  // CMU BVH units are 1/0.45 inch scaled: 1 unit = 0.056444 m (DESIGN.md).
  static constexpr double kCmuUnitM = 0.056444;

  static Expected<Bvh> parse(std::string_view text, double unit_m = kCmuUnitM);
  static Expected<Bvh> load(const std::string& path, double unit_m = kCmuUnitM);

  const std::vector<BvhJoint>& joints() const { return joints_; }
  size_t frame_count() const { return frames_.size(); }
  double frame_time_s() const { return frame_time_s_; }
  size_t channel_count() const { return channel_count_; }
  // Index of the joint (or end site, named "<parent>_end") called name; -1 if absent.
  int index(std::string_view name) const;
  // Raw channel values of a frame (degrees and file units).
  const std::vector<double>& frame(size_t i) const { return frames_.at(i); }

  BvhPose pose(size_t frame) const;
  // Forward kinematics of arbitrary channel values (same layout as a frame).
  BvhPose pose_of(const std::vector<double>& values) const;

 private:
  std::vector<BvhJoint> joints_;
  std::vector<std::vector<double>> frames_;
  double frame_time_s_ = 0;
  double unit_m_ = 1;
  size_t channel_count_ = 0;
};

}  // namespace mimic::motion
