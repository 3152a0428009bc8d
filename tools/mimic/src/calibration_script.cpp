#include "calibration_script.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace mimic::cli {
namespace {
struct ScriptError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
void check_keys(const YAML::Node& n, const std::set<std::string>& allowed,
                const std::string& where) {
  if (!n.IsMap()) throw ScriptError(where + ": expected a map");
  for (const auto& kv : n)
    if (!allowed.count(kv.first.as<std::string>()))
      throw ScriptError("unknown key '" + where + "." + kv.first.as<std::string>() + "'");
}
std::vector<double> pose(const YAML::Node& n, const std::string& where,
                         const robot_model::RobotProfile& p, const std::vector<double>& neutral) {
  if (!n || !n.IsMap()) throw ScriptError(where + ": expected a map joint -> rad");
  std::vector<double> q = neutral;
  for (const auto& kv : n) {
    const auto joint = kv.first.as<std::string>();
    const auto idx = p.index(joint);
    if (!idx) throw ScriptError(where + "." + joint + ": robot " + p.id() + " has no such joint");
    const double v = kv.second.as<double>();
    const auto& j = p.joints()[*idx];
    if (!std::isfinite(v) || v < j.lower_rad || v > j.upper_rad)
      throw ScriptError(where + "." + joint + ": " + std::to_string(v) +
                        " outside the URDF limits [" + std::to_string(j.lower_rad) + ", " +
                        std::to_string(j.upper_rad) + "]");
    q[*idx] = v;
  }
  return q;
}
double min_jerk(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * t * (10 - 15 * t + 6 * t * t);
}
}  // namespace

std::vector<double> CalibrationScript::at(const CalibrationMotion& m, double t) const {
  // hold at start, start -> end, hold at end, end -> start
  double s = 0;
  if (t < hold_s)
    s = 0;
  else if (t < hold_s + m.duration_s)
    s = min_jerk((t - hold_s) / m.duration_s);
  else if (t < 2 * hold_s + m.duration_s)
    s = 1;
  else
    s = 1 - min_jerk((t - 2 * hold_s - m.duration_s) / m.duration_s);
  std::vector<double> q(m.start.size());
  for (size_t i = 0; i < q.size(); ++i) q[i] = m.start[i] + s * (m.end[i] - m.start[i]);
  return q;
}

Expected<CalibrationScript> load_calibration_script(const std::string& path,
                                                    const robot_model::RobotProfile& p) {
  CalibrationScript s;
  try {
    const YAML::Node y = YAML::LoadFile(path);
    check_keys(y, {"robot", "repetitions", "hold_s", "learn", "motions"}, "script");
    s.robot = y["robot"] ? y["robot"].as<std::string>() : "";
    if (s.robot != p.id())
      throw ScriptError("script.robot: '" + s.robot + "' but the robot is '" + p.id() + "'");
    if (y["repetitions"]) s.repetitions = y["repetitions"].as<int>();
    if (s.repetitions < 1 || s.repetitions > 100) throw ScriptError("script.repetitions: 1..100");
    if (y["hold_s"]) s.hold_s = y["hold_s"].as<double>();
    if (!(s.hold_s >= 0 && s.hold_s <= 10)) throw ScriptError("script.hold_s: 0..10");
    if (!y["learn"] || !y["learn"].IsMap())
      throw ScriptError("script.learn: expected a map joint -> [feature patterns]");
    for (const auto& kv : y["learn"]) {
      const auto joint = kv.first.as<std::string>();
      if (!p.index(joint)) throw ScriptError("script.learn." + joint + ": robot has no such joint");
      s.learn[joint] = kv.second.as<std::vector<std::string>>();
    }
    const auto neutral = *p.posture();
    if (!y["motions"] || !y["motions"].IsSequence() || y["motions"].size() == 0)
      throw ScriptError("script.motions: expected a non-empty list");
    std::set<std::string> names;
    for (size_t i = 0; i < y["motions"].size(); ++i) {
      const YAML::Node m = y["motions"][i];
      const std::string where = "script.motions[" + std::to_string(i) + "]";
      check_keys(m, {"name", "say", "duration_s", "start", "end"}, where);
      CalibrationMotion cm;
      cm.name = m["name"] ? m["name"].as<std::string>() : "";
      if (cm.name.empty() || !names.insert(cm.name).second)
        throw ScriptError(where + ".name: missing or repeated");
      cm.say = m["say"] ? m["say"].as<std::string>() : cm.name;
      if (m["duration_s"]) cm.duration_s = m["duration_s"].as<double>();
      if (!(cm.duration_s >= 0.1 && cm.duration_s <= 60))
        throw ScriptError(where + ".duration_s: 0.1..60");
      cm.start = pose(m["start"], where + ".start", p, neutral);
      cm.end = pose(m["end"], where + ".end", p, neutral);
      s.motions.push_back(std::move(cm));
    }
  } catch (const ScriptError& e) {
    return fail("calibration script " + path + ": " + e.what());
  } catch (const YAML::Exception& e) {
    return fail("calibration script " + path + ": " + e.what());
  }
  return s;
}

}  // namespace mimic::cli
