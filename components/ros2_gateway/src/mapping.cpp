#include "mimic/ros2_gateway/mapping.hpp"

#include <algorithm>
#include <set>

#include "mimic/core/dds.hpp"
#include "mimic/ros2/names.hpp"

namespace mimic::ros2_gateway {
namespace {

bool contains(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

Expected<Mapping> parse_entry(const YAML::Node& e, bool publish, const std::string& where,
                              const std::string& ros_namespace) {
  if (!e.IsMap()) return fail(where + ": expected a map {kind, from, to, ...}");
  static const std::set<std::string> keys{"kind", "from",         "to",
                                          "qos",  "parent_frame", "frame_prefix"};
  Mapping m;
  m.publish = publish;
  try {
    for (const auto& kv : e) {
      const auto k = kv.first.as<std::string>();
      if (keys.count(k) == 0) return fail(where + ": unknown key '" + k + "'");
      const auto v = kv.second.as<std::string>();
      if (k == "kind") m.kind = v;
      if (k == "from") m.from = v;
      if (k == "to") m.to = v;
      if (k == "qos") m.qos = v;
      if (k == "parent_frame") m.parent_frame = v;
      if (k == "frame_prefix") m.frame_prefix = v;
    }
  } catch (const YAML::Exception& ex) {
    return fail(where + ": " + ex.what());
  }
  const auto& kinds = publish ? publish_kinds() : subscribe_kinds();
  if (!contains(kinds, m.kind))
    return fail(where + ": kind '" + m.kind + "' is not one of " + join(kinds));
  if (m.from.empty() || m.to.empty()) return fail(where + ": 'from' and 'to' are required");
  const std::string& mimic_topic = publish ? m.from : m.to;
  if (mimic_topic.rfind("rt/", 0) == 0 || mimic_topic[0] == '/')
    return fail(where + ": '" + mimic_topic + "' is a ROS 2 name; the mimic side is a mimic topic");
  auto dds = ros2::dds_topic(publish ? m.to : m.from, ros_namespace);
  if (!dds) return fail(where + ": " + dds.error().message);
  m.dds_ros = *dds;
  if (!m.qos.empty() && !dds::Qos::by_name(m.qos))
    return fail(where + ": " + dds::Qos::by_name(m.qos).error().message);
  return m;
}

}  // namespace

const std::vector<std::string>& publish_kinds() {
  static const std::vector<std::string> k{"joint_state", "joint_command", "joint_target", "body_tf",
                                          "hand_target", "stereo_view",   "camera_image"};
  return k;
}

const std::vector<std::string>& subscribe_kinds() {
  static const std::vector<std::string> k{"walk_twist", "joint_goal"};
  return k;
}

Expected<std::vector<Mapping>> parse_mapping(const YAML::Node& root,
                                             const std::string& ros_namespace) {
  if (!root.IsMap()) return fail("mapping: expected a map with 'publish' and/or 'subscribe'");
  std::vector<Mapping> out;
  for (const auto& kv : root) {
    const auto section = kv.first.as<std::string>();
    if (section != "publish" && section != "subscribe")
      return fail("mapping: unknown key '" + section + "' (publish, subscribe)");
    if (kv.second.IsNull()) continue;
    if (!kv.second.IsSequence()) return fail("mapping: '" + section + "' must be a list");
    size_t i = 0;
    for (const auto& e : kv.second) {
      auto m = parse_entry(e, section == "publish",
                           "mapping: " + section + "[" + std::to_string(i++) + "]", ros_namespace);
      if (!m) return fail(m.error().message);
      out.push_back(std::move(*m));
    }
  }
  std::set<std::string> ros_topics;
  for (const auto& m : out) {
    if (!m.publish) continue;
    if (!ros_topics.insert(m.dds_ros).second)
      return fail("mapping: two entries publish on the ROS 2 topic " + *ros2::ros_topic(m.dds_ros));
  }
  return out;
}

Expected<std::vector<Mapping>> load_mapping(const std::string& path,
                                            const std::string& ros_namespace) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    return fail("mapping file " + path + ": " + e.what());
  }
  auto m = parse_mapping(root, ros_namespace);
  if (!m) return fail(path + ": " + m.error().message);
  return m;
}

const char* default_mapping_yaml() {
  return R"(publish:
  - {kind: joint_state, from: robot/joint_state, to: /mimic/joint_states}
  - {kind: joint_command, from: robot/joint_command, to: /mimic/joint_command}
  - {kind: joint_target, from: robot/joint_target, to: /mimic/joint_target}
  - {kind: body_tf, from: operator/body_pose, to: /tf, parent_frame: operator, frame_prefix: "operator/"}
  - {kind: hand_target, from: robot/hand_target, to: /mimic/hand_target}
  - {kind: stereo_view, from: operator/stereo_view, to: /mimic/stereo_view/compressed}
  - {kind: camera_image, from: robot/camera, to: /mimic/camera/image_raw}
)";
}

}  // namespace mimic::ros2_gateway
