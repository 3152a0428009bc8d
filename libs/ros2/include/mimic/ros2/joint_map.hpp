#pragma once
// Joint names between a mimic robot profile and a ROS 2 robot (docs/ros2.md).
//
// The profile's joints have ROS 2 names (the same, unless `names` renames them). A ROS 2
// sensor_msgs/JointState may list the joints in any order, list joints mimic does not know (they
// are ignored) and leave some out (missing); a controller's command lists its own joints in its own
// order (command_order), each of which must be a profile joint.
#include <cstddef>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/ros2/msgs.hpp"

namespace mimic::ros2 {

class JointMap {
 public:
  // profile: the profile's joint names, in its order; names: profile name -> ROS 2 name (joints
  // not named keep their name). Errors: a renamed joint the profile does not have, two joints
  // with one ROS 2 name.
  static Expected<JointMap> create(const std::vector<std::string>& profile,
                                   const std::map<std::string, std::string>& names);

  size_t size() const { return ros_names_.size(); }
  // The ROS 2 names, in the profile's order.
  const std::vector<std::string>& ros_names() const { return ros_names_; }
  // The profile indices of a controller's joints (ROS 2 names, its order; empty = every profile
  // joint in the profile's order). Error: a joint that is not mapped, or named twice.
  Expected<std::vector<size_t>> command_order(const std::vector<std::string>& controller) const;

  struct StateUpdate {
    size_t matched = 0;  // profile joints the message had a position for
    size_t unknown = 0;  // names in the message that are not profile joints
    bool valid = true;   // false: sizes inconsistent or a non-finite position (nothing taken)
  };
  // Copies the message's positions (and velocities / efforts when present) into the profile-order
  // vectors (each of size()); seen[i] is set for every profile joint it had.
  StateUpdate apply(const JointState& msg, std::vector<double>& positions,
                    std::vector<double>& velocities, std::vector<double>& efforts,
                    std::vector<bool>& seen) const;

 private:
  std::vector<std::string> ros_names_;
  std::unordered_map<std::string, size_t> index_;  // ROS 2 name -> profile index
};

}  // namespace mimic::ros2
