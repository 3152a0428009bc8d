#include "mimic/retargeter/mapping.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>
#include <stdexcept>

#include "mimic/retargeter/body_input.hpp"
#include "mimic/robot_model/profile.hpp"

namespace mimic::retargeter {
namespace {
namespace fs = std::filesystem;

struct MappingError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void check_keys(const YAML::Node& n, const std::set<std::string>& allowed,
                const std::string& where) {
  if (!n.IsMap()) throw MappingError(where + ": expected a map");
  for (const auto& kv : n) {
    const auto k = kv.first.as<std::string>();
    if (allowed.count(k) == 0) throw MappingError("unknown key '" + where + "." + k + "'");
  }
}

template <class T>
T get_or(const YAML::Node& n, const char* key, T fallback, const std::string& where) {
  if (!n[key]) return fallback;
  try {
    return n[key].as<T>();
  } catch (const YAML::Exception&) {
    throw MappingError(where + "." + key + ": wrong type");
  }
}

std::string need(const YAML::Node& n, const char* key, const std::string& where) {
  if (!n[key]) throw MappingError(where + ": missing '" + key + "'");
  return get_or<std::string>(n, key, "", where);
}

int axis_index(const std::string& a, const std::string& where, bool headset) {
  if (headset) {
    if (a == "roll") return 0;
    if (a == "pitch") return 1;
    if (a == "yaw") return 2;
    throw MappingError(where + ".axis: '" + a + "' is not roll | pitch | yaw");
  }
  if (a == "x") return 0;
  if (a == "y") return 1;
  if (a == "z") return 2;
  throw MappingError(where + ".axis: '" + a + "' is not x | y | z");
}

Side side_of(const std::string& s, const std::string& where) {
  if (s == "left") return Side::left;
  if (s == "right") return Side::right;
  throw MappingError(where + ".side: '" + s + "' is not left | right");
}

uint32_t segment(const YAML::Node& n, const char* key, const std::string& where) {
  const std::string name = need(n, key, where);
  const uint32_t id = mvn_segment_id(name);
  if (id == 0) throw MappingError(where + "." + key + ": unknown MVN segment '" + name + "'");
  return id;
}

const std::set<std::string> kAxes{"left_x",  "left_y",       "right_x",
                                  "right_y", "left_trigger", "right_trigger"};

JointSource parse_source(const YAML::Node& n, const std::string& where,
                         const robot_model::JointInfo& joint, const std::string& group) {
  static const std::set<std::string> common{"source", "scale", "offset_rad", "deadband_rad"};
  const std::string kind = need(n, "source", where);
  std::set<std::string> allowed = common;
  JointSource s;
  if (kind == "rotation") {
    s.kind = SourceKind::rotation;
    allowed.insert({"parent", "child", "axis"});
    check_keys(n, allowed, where);
    s.parent = segment(n, "parent", where);
    s.child = segment(n, "child", where);
    s.axis = axis_index(need(n, "axis", where), where, false);
  } else if (kind == "arm") {
    s.kind = SourceKind::arm;
    allowed.insert({"side", "angle"});
    check_keys(n, allowed, where);
    s.side = side_of(need(n, "side", where), where);
    const std::string a = need(n, "angle", where);
    if (a == "shoulder_pitch")
      s.arm_angle = ArmAngle::shoulder_pitch;
    else if (a == "shoulder_roll")
      s.arm_angle = ArmAngle::shoulder_roll;
    else if (a == "elbow_yaw")
      s.arm_angle = ArmAngle::elbow_yaw;
    else if (a == "elbow_roll")
      s.arm_angle = ArmAngle::elbow_roll;
    else
      throw MappingError(where + ".angle: '" + a +
                         "' is not shoulder_pitch | shoulder_roll | elbow_yaw | elbow_roll");
  } else if (kind == "headset") {
    s.kind = SourceKind::headset;
    allowed.insert("axis");
    check_keys(n, allowed, where);
    s.axis = axis_index(need(n, "axis", where), where, true);
  } else if (kind == "stick_rate" || kind == "trigger") {
    s.kind = kind == "trigger" ? SourceKind::trigger : SourceKind::stick_rate;
    allowed.insert({"axis", "rate_radps", "invert"});
    check_keys(n, allowed, where);
    s.gamepad_axis = need(n, "axis", where);
    if (kAxes.count(s.gamepad_axis) == 0)
      throw MappingError(where + ".axis: unknown gamepad axis '" + s.gamepad_axis + "'");
    s.rate_radps = get_or(n, "rate_radps", 1.0, where);
    s.invert = get_or(n, "invert", false, where);
  } else if (kind == "ankle_parallel") {
    s.kind = SourceKind::ankle_parallel;
    allowed.insert({"side", "angle"});
    check_keys(n, allowed, where);
    s.side = side_of(need(n, "side", where), where);
    const std::string a = need(n, "angle", where);
    if (a != "pitch" && a != "roll")
      throw MappingError(where + ".angle: '" + a + "' is not pitch | roll");
    s.ankle_pitch = a == "pitch";
  } else if (kind == "copy") {
    s.kind = SourceKind::copy;
    allowed.insert("of");
    check_keys(n, allowed, where);
    s.copy_of = need(n, "of", where);
  } else if (kind == "learned") {
    s.kind = SourceKind::learned;
    check_keys(n, allowed, where);
  } else {
    throw MappingError(where + ".source: unknown source '" + kind + "'");
  }
  static const std::map<std::string, std::set<SourceKind>> kGroups{
      {"body_pose", {SourceKind::rotation, SourceKind::arm, SourceKind::learned}},
      {"skeleton", {SourceKind::arm}},
      {"headset", {SourceKind::headset}},
      {"gamepad", {SourceKind::stick_rate, SourceKind::trigger}},
      {"derived", {SourceKind::ankle_parallel, SourceKind::copy}}};
  if (kGroups.at(group).count(s.kind) == 0)
    throw MappingError(where + ": source '" + kind + "' does not belong in " + group);
  s.map.scale = get_or(n, "scale", 1.0, where);
  s.map.offset_rad = get_or(n, "offset_rad", 0.0, where);
  s.map.deadband_rad = get_or(n, "deadband_rad", 0.0, where);
  if (!std::isfinite(s.map.scale) || !std::isfinite(s.map.offset_rad) || !(s.map.deadband_rad >= 0))
    throw MappingError(where + ": scale/offset must be finite and deadband >= 0");
  s.map.lower_rad = joint.lower_rad;
  s.map.upper_rad = joint.upper_rad;
  return s;
}

template <class T>
void num(const YAML::Node& n, const char* key, T& v, const std::string& where, double lo,
         double hi) {
  v = get_or<T>(n, key, v, where);
  if (!(static_cast<double>(v) >= lo && static_cast<double>(v) <= hi))
    throw MappingError(where + "." + key + ": " + std::to_string(v) + " outside [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "]");
}
}  // namespace

std::string default_mapping_path(const robot_model::RobotProfile& profile) {
  return (fs::path(profile.urdf_path()).parent_path() / "retarget.yaml").string();
}

Expected<Mapping> load_mapping(const std::string& path, const robot_model::RobotProfile& profile) {
  Mapping m;
  try {
    const YAML::Node y = YAML::LoadFile(path);
    check_keys(y,
               {"robot", "min_confidence", "body_pose", "skeleton", "headset", "gamepad", "derived",
                "walk", "hands", "posture_buttons", "model"},
               "mapping");
    m.robot = need(y, "robot", "mapping");
    if (m.robot != profile.id())
      throw MappingError("mapping.robot: '" + m.robot + "' but the robot profile is '" +
                         profile.id() + "'");
    num(y, "min_confidence", m.min_confidence, "mapping", 0, 1);
    for (const char* group : {"body_pose", "skeleton", "headset", "gamepad", "derived"}) {
      const YAML::Node g = y[group];
      if (!g) continue;
      if (!g.IsMap())
        throw MappingError(std::string(group) + ": expected a map of joint -> source");
      auto& out = std::string(group) == "body_pose"  ? m.body_pose
                  : std::string(group) == "skeleton" ? m.skeleton
                  : std::string(group) == "headset"  ? m.headset
                  : std::string(group) == "gamepad"  ? m.gamepad
                                                     : m.derived;
      for (const auto& kv : g) {
        const std::string joint = kv.first.as<std::string>();
        const std::string where = std::string(group) + "." + joint;
        const auto idx = profile.index(joint);
        if (!idx)
          throw MappingError(where + ": robot " + profile.id() + " has no joint '" + joint + "'");
        out[joint] = parse_source(kv.second, where, profile.joints()[*idx], group);
      }
    }
    for (const auto& [joint, s] : m.derived) {
      if (s.kind == SourceKind::copy && !profile.index(s.copy_of))
        throw MappingError("derived." + joint + ".of: robot has no joint '" + s.copy_of + "'");
    }
    if (const YAML::Node w = y["walk"]) {
      const std::string where = "walk";
      check_keys(
          w,
          {"from_body", "window_s", "velocity_scale", "turn_scale", "min_normalised",
           "max_forward_mps", "max_side_mps", "max_turn_radps", "area_radius_m", "stick_deadzone"},
          where);
      m.walk.from_body = get_or(w, "from_body", m.walk.from_body, where);
      num(w, "window_s", m.walk.window_s, where, 0.001, 2);
      num(w, "velocity_scale", m.walk.velocity_scale, where, 0, 1000);
      num(w, "turn_scale", m.walk.turn_scale, where, 0, 1000);
      num(w, "min_normalised", m.walk.min_normalised, where, 0, 1);
      num(w, "max_forward_mps", m.walk.max_forward_mps, where, 0, 5);
      num(w, "max_side_mps", m.walk.max_side_mps, where, 0, 5);
      num(w, "max_turn_radps", m.walk.max_turn_radps, where, 0, 10);
      num(w, "area_radius_m", m.walk.area_radius_m, where, 0, 1000);
      num(w, "stick_deadzone", m.walk.stick_deadzone, where, 0, 0.9);
    }
    if (const YAML::Node h = y["hands"]) {
      const std::string where = "hands";
      check_keys(h,
                 {"enabled", "left_chain", "right_chain", "position_scale", "orientation",
                  "max_position_error_m"},
                 where);
      m.hands.enabled = get_or(h, "enabled", m.hands.enabled, where);
      m.hands.left_chain = get_or(h, "left_chain", m.hands.left_chain, where);
      m.hands.right_chain = get_or(h, "right_chain", m.hands.right_chain, where);
      num(h, "position_scale", m.hands.position_scale, where, 0.01, 100);
      m.hands.orientation = get_or(h, "orientation", m.hands.orientation, where);
      num(h, "max_position_error_m", m.hands.max_position_error_m, where, 1e-5, 1);
      if (m.hands.enabled)
        for (const auto& c : {m.hands.left_chain, m.hands.right_chain})
          if (!profile.chain(c))
            throw MappingError("hands: robot " + profile.id() + " has no chain '" + c + "'");
    }
    if (const YAML::Node b = y["posture_buttons"]) {
      static const std::set<std::string> buttons{"a",
                                                 "b",
                                                 "x",
                                                 "y",
                                                 "dpad_up",
                                                 "dpad_down",
                                                 "dpad_left",
                                                 "dpad_right",
                                                 "left_shoulder",
                                                 "right_shoulder",
                                                 "back",
                                                 "guide"};
      if (!b.IsMap()) throw MappingError("posture_buttons: expected a map button -> posture");
      m.posture_buttons.clear();
      for (const auto& kv : b) {
        const auto button = kv.first.as<std::string>();
        const auto posture = kv.second.as<std::string>();
        if (buttons.count(button) == 0)
          throw MappingError("posture_buttons." + button + ": unknown button");
        if (!profile.posture(posture))
          throw MappingError("posture_buttons." + button + ": robot has no posture '" + posture +
                             "'");
        m.posture_buttons[button] = posture;
      }
    }
    if (y["model"]) {
      m.model_file = get_or<std::string>(y, "model", "", "mapping");
      if (!m.model_file.empty() && fs::path(m.model_file).is_relative())
        m.model_file = (fs::path(path).parent_path() / m.model_file).string();
    }
    bool any_learned = false;
    for (const auto& [j, s] : m.body_pose) any_learned |= s.kind == SourceKind::learned;
    if (any_learned && m.model_file.empty())
      throw MappingError("mapping: joints use source 'learned' but no 'model' file is given");
  } catch (const MappingError& e) {
    return fail("mapping " + path + ": " + e.what());
  } catch (const YAML::Exception& e) {
    return fail("mapping " + path + ": " + e.what());
  }
  return m;
}

}  // namespace mimic::retargeter
