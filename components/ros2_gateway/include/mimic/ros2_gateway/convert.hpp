#pragma once
// mimic messages <-> ROS 2 messages (docs/ros2.md). No DDS: the gateway's node moves them.
//
// Stamps: a ROS 2 header's stamp is the mimic sample's publish stamp (when the stage computed it,
// CLOCK_REALTIME), frame_id the mimic header's. Quaternions: mimic's are (w, x, y, z), ROS 2's
// (x, y, z, w). Frames: the operator's body is a tree of TF frames under `parent` (the MVN world:
// x forward, y left, z up, as ROS REP 103), one per segment, named prefix + MVN segment name.
#include <optional>
#include <string>

#include "mimic/msg/all.hpp"
#include "mimic/ros2/msgs.hpp"

namespace mimic::ros2_gateway {

ros2::Header to_ros_header(const msg::Header& h);

// robot/joint_state, robot/joint_command, robot/joint_target -> sensor_msgs/JointState
ros2::JointState to_ros(const msg::JointState& m);
ros2::JointState to_ros(const msg::JointCommand& m);
ros2::JointState to_ros(const msg::JointTarget& m);

// operator/body_pose -> tf2_msgs/TFMessage: one transform per segment, parent -> prefix + name
// (segments with an id outside MVN's 23 are named prefix + "segment_<id>")
ros2::TFMessage to_tf(const msg::BodyPose& m, const std::string& parent, const std::string& prefix);

// robot/hand_target -> geometry_msgs/PoseStamped of one hand; nullopt while that goal is invalid
std::optional<ros2::PoseStamped> to_pose(const msg::HandTarget& m, bool left);

// operator/stereo_view (JPEG) -> sensor_msgs/CompressedImage (format "jpeg")
ros2::CompressedImage to_ros(const msg::CompressedImage& m);
// robot/camera (rgb8 / bgr8 / mono8) -> sensor_msgs/Image
ros2::Image to_ros(const msg::ColorImage& m);

// In: geometry_msgs/Twist (linear.x forward, linear.y left, angular.z counter-clockwise, as a
// mobile base's cmd_vel) -> robot/walk_target for robot; nullopt when a value is not finite
std::optional<msg::WalkCommand> to_walk(const ros2::Twist& t, const std::string& robot);
// In: sensor_msgs/JointState (e.g. a ROS 2 planner's or teleop node's joint goals) ->
// robot/joint_target for robot, through mimic's safety filter; nullopt when it is malformed
// (sizes, non-finite positions)
std::optional<msg::JointTarget> to_target(const ros2::JointState& s, const std::string& robot);

}  // namespace mimic::ros2_gateway
