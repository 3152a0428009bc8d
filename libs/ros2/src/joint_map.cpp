#include "mimic/ros2/joint_map.hpp"

#include <cmath>
#include <set>

namespace mimic::ros2 {

Expected<JointMap> JointMap::create(const std::vector<std::string>& profile,
                                    const std::map<std::string, std::string>& names) {
  JointMap m;
  std::set<std::string> known(profile.begin(), profile.end());
  for (const auto& [from, to] : names) {
    if (known.count(from) == 0)
      return fail("joint_names: '" + from + "' is not a joint of the robot profile");
    if (to.empty()) return fail("joint_names: '" + from + "' is mapped to an empty name");
  }
  for (size_t i = 0; i < profile.size(); ++i) {
    const auto it = names.find(profile[i]);
    const std::string ros = it == names.end() ? profile[i] : it->second;
    if (!m.index_.emplace(ros, i).second)
      return fail("joint_names: two joints are named '" + ros + "' in ROS 2");
    m.ros_names_.push_back(ros);
  }
  return m;
}

Expected<std::vector<size_t>> JointMap::command_order(
    const std::vector<std::string>& controller) const {
  std::vector<size_t> order;
  if (controller.empty()) {
    for (size_t i = 0; i < ros_names_.size(); ++i) order.push_back(i);
    return order;
  }
  std::set<size_t> used;
  for (const auto& name : controller) {
    const auto it = index_.find(name);
    if (it == index_.end())
      return fail("controller joint '" + name + "' is not a joint of the robot (ROS 2 names: see " +
                  "joint_names)");
    if (!used.insert(it->second).second)
      return fail("controller joint '" + name + "' is listed twice");
    order.push_back(it->second);
  }
  return order;
}

JointMap::StateUpdate JointMap::apply(const JointState& msg, std::vector<double>& positions,
                                      std::vector<double>& velocities, std::vector<double>& efforts,
                                      std::vector<bool>& seen) const {
  StateUpdate u;
  const size_t n = msg.name().size();
  const bool has_v = !msg.velocity().empty(), has_e = !msg.effort().empty();
  if (msg.position().size() != n || (has_v && msg.velocity().size() != n) ||
      (has_e && msg.effort().size() != n)) {
    u.valid = false;
    return u;
  }
  for (size_t k = 0; k < n; ++k) {
    if (!std::isfinite(msg.position()[k]) || (has_v && !std::isfinite(msg.velocity()[k])) ||
        (has_e && !std::isfinite(msg.effort()[k]))) {
      if (index_.count(msg.name()[k]) != 0) {
        u.valid = false;
        return u;
      }
    }
  }
  for (size_t k = 0; k < n; ++k) {
    const auto it = index_.find(msg.name()[k]);
    if (it == index_.end()) {
      ++u.unknown;
      continue;
    }
    const size_t i = it->second;
    positions[i] = msg.position()[k];
    velocities[i] = has_v ? msg.velocity()[k] : 0.0;
    efforts[i] = has_e ? msg.effort()[k] : 0.0;
    if (!seen[i]) ++u.matched;
    seen[i] = true;
  }
  return u;
}

}  // namespace mimic::ros2
