#pragma once
// The gateway's mapping file (docs/ros2.md, "ros2_gateway"): which mimic topics appear as which
// ROS 2 topics, and which ROS 2 topics feed which mimic topics.
//
//   publish:                       # mimic -> ROS 2
//     - {kind: joint_state, from: robot/joint_state, to: /mimic/joint_states}
//     - {kind: body_tf, from: operator/body_pose, to: /tf, parent_frame: operator, frame_prefix:
//     "operator/"}
//   subscribe:                     # ROS 2 -> mimic
//     - {kind: walk_twist, from: /mimic/cmd_vel, to: robot/walk_target}
//
// mimic topic names are relative to dds.topic_namespace; ROS 2 names absolute or relative to the
// gateway's ros_namespace. Every key is checked: an unknown key, kind or QoS name is an error that
// names the entry.
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "mimic/core/expected.hpp"

namespace mimic::ros2_gateway {

struct Mapping {
  bool publish = true;  // true: mimic -> ROS 2; false: ROS 2 -> mimic
  std::string kind;
  std::string from, to;  // as written
  std::string dds_ros;   // the ROS 2 side's DDS topic ("rt/...")
  std::string qos;       // QoS profile name of the ROS 2 side ("" = the kind's default)
  std::string parent_frame = "operator";   // body_tf
  std::string frame_prefix = "operator/";  // body_tf
};

// Kinds: publish joint_state | joint_command | joint_target | body_tf | hand_target (to/left,
// to/right) | stereo_view | camera_image; subscribe walk_twist | joint_goal.
const std::vector<std::string>& publish_kinds();
const std::vector<std::string>& subscribe_kinds();

// The mappings of a parsed mapping file; ros_namespace resolves relative ROS 2 names.
Expected<std::vector<Mapping>> parse_mapping(const YAML::Node& root,
                                             const std::string& ros_namespace);
Expected<std::vector<Mapping>> load_mapping(const std::string& path,
                                            const std::string& ros_namespace);
// The built-in mapping (when no file is given): docs/ros2.md lists it.
const char* default_mapping_yaml();

}  // namespace mimic::ros2_gateway
