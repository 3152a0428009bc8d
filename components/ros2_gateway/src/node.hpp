#pragma once
// ros2_gateway: mimic's topics as ROS 2 topics and ROS 2 topics into mimic, on the same DDS
// domain, with ROS 2's names, types and QoS: no bridge to another middleware, no ROS install
// (docs/ros2.md). What goes where is the mapping file (mapping.hpp); the default publishes the
// robot's state, commands and targets, the operator's body as /tf, the hand targets and the
// cameras, and takes nothing in (a ROS 2 input is an explicit choice: it can move the robot,
// through the safety filter).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mimic/core/runtime.hpp"
#include "mimic/core/wakeup.hpp"
#include "mimic/ros2_gateway/mapping.hpp"

namespace mimic::ros2_gateway {

struct Ros2GatewayConfig {
  std::string mapping;
  std::string ros_namespace;
  std::string robot = "nao_v5";
  template <class V>
  void visit(V& v) {
    v("mapping", mapping,
      "mapping file (YAML: publish / subscribe lists, docs/ros2.md); \"\" = the built-in one");
    v("namespace", ros_namespace, "ROS 2 namespace for relative ROS 2 names (\"\" = the root)");
    v("robot", robot, "robot profile id the subscribed inputs are for (walk_twist, joint_goal)");
  }
};

class Ros2GatewayNode {
 public:
  static constexpr const char* kName = "ros2_gateway";
  static constexpr const char* kDescription =
      "ros2_gateway: mimic topics as ROS 2 topics (JointState, /tf, PoseStamped, images) and ROS 2 "
      "topics into mimic (Twist, JointState), by a mapping file (docs/ros2.md).";
  using Config = Ros2GatewayConfig;

  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context&) {}

  struct Bridge {
    std::string name;     // "robot/joint_state -> /mimic/joint_states"
    std::string counter;  // health counter prefix
    std::function<void()> pump;
    uint64_t forwarded = 0, refused = 0;
  };

 private:
  void add(const Mapping& m, Context& ctx);
  Config cfg_;
  std::vector<std::unique_ptr<Bridge>> bridges_;
  Wakeup wakeup_;
};

}  // namespace mimic::ros2_gateway
