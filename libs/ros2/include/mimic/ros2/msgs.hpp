#pragma once
// The ROS 2 message types mimic speaks (idl/ros2/*.idl), under short C++ names. Their registered
// DDS type names are ROS 2's ("sensor_msgs::msg::dds_::JointState_"), so ROS 2 nodes on either
// rmw (Fast DDS, Cyclone DDS) read and write them; docs/ros2.md.
#include "mimic/msg/all.hpp"

namespace mimic::ros2 {

using Time = ::builtin_interfaces::msg::dds_::Time_;
using Duration = ::builtin_interfaces::msg::dds_::Duration_;
using Header = ::std_msgs::msg::dds_::Header_;
using MultiArrayDimension = ::std_msgs::msg::dds_::MultiArrayDimension_;
using MultiArrayLayout = ::std_msgs::msg::dds_::MultiArrayLayout_;
using Float64MultiArray = ::std_msgs::msg::dds_::Float64MultiArray_;
using Point = ::geometry_msgs::msg::dds_::Point_;
using Quaternion = ::geometry_msgs::msg::dds_::Quaternion_;
using Vector3 = ::geometry_msgs::msg::dds_::Vector3_;
using Pose = ::geometry_msgs::msg::dds_::Pose_;
using PoseStamped = ::geometry_msgs::msg::dds_::PoseStamped_;
using Transform = ::geometry_msgs::msg::dds_::Transform_;
using TransformStamped = ::geometry_msgs::msg::dds_::TransformStamped_;
using Twist = ::geometry_msgs::msg::dds_::Twist_;
using JointState = ::sensor_msgs::msg::dds_::JointState_;
using Image = ::sensor_msgs::msg::dds_::Image_;
using CompressedImage = ::sensor_msgs::msg::dds_::CompressedImage_;
using TFMessage = ::tf2_msgs::msg::dds_::TFMessage_;
using JointTrajectoryPoint = ::trajectory_msgs::msg::dds_::JointTrajectoryPoint_;
using JointTrajectory = ::trajectory_msgs::msg::dds_::JointTrajectory_;

}  // namespace mimic::ros2
