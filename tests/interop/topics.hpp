#pragma once
// The interop protocol's topics (shared with c_echo.c, whose table mimic_idlgen.py writes):
// mimic::msg::X -> "interop/X"; a ROS 2 type pkg::msg::dds_::X_ -> "rt/mimic_interop/pkg/X" (a
// ROS 2 topic name); + "/ping" (the test writes) and "/pong" (the peer echoes). The peers also
// echo sensor_msgs JointState from "rt/joint_states" (ROS 2's /joint_states) to kJointStatesEcho.
#include <cstring>
#include <string>

#include "mimic/msg/reflect.hpp"

namespace mimic::interop {

constexpr const char* kJointStates = "rt/joint_states";
constexpr const char* kJointStatesEcho = "rt/mimic_interop/joint_states_echo";

template <class T>
std::string topic_base() {
  const std::string name = msg::TypeName<T>::value;
  constexpr const char* kMimic = "mimic::msg::";
  if (name.rfind(kMimic, 0) == 0) return "interop/" + name.substr(std::strlen(kMimic));
  const std::string pkg = name.substr(0, name.find("::"));
  std::string type = name.substr(name.rfind("::") + 2);
  type.pop_back();  // the trailing '_' of ROS 2's DDS type names
  return "rt/mimic_interop/" + pkg + "/" + type;
}

}  // namespace mimic::interop
