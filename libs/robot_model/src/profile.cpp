#include "mimic/robot_model/profile.hpp"

#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <kdl/tree.hpp>

#ifndef MIMIC_SOURCE_ROBOTS_DIR
#define MIMIC_SOURCE_ROBOTS_DIR ""
#endif

namespace mimic::robot_model {
namespace {

namespace fs = std::filesystem;

struct ProfileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void check_keys(const YAML::Node& n, const std::set<std::string>& allowed,
                const std::string& where) {
  if (!n.IsMap()) throw ProfileError(where + ": expected a map");
  for (const auto& kv : n) {
    const auto k = kv.first.as<std::string>();
    if (allowed.count(k) == 0)
      throw ProfileError("unknown key '" + (where.empty() ? k : where + "." + k) + "'");
  }
}

template <class T>
T get(const YAML::Node& n, const char* key, const std::string& where) {
  if (!n[key]) throw ProfileError(where + ": missing '" + key + "'");
  try {
    return n[key].as<T>();
  } catch (const YAML::Exception&) {
    throw ProfileError(where + "." + key + ": wrong type");
  }
}

KDL::Frame to_kdl(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  return KDL::Frame(KDL::Rotation::Quaternion(x, y, z, w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

// A KDL tree from urdfdom (what kdl_parser does, without its ROS dependencies).
void add_children(const urdf::LinkConstSharedPtr& link, KDL::Tree& tree) {
  for (const auto& child : link->child_links) {
    const auto& j = child->parent_joint;
    const KDL::Frame origin = to_kdl(j->parent_to_joint_origin_transform);
    const KDL::Vector axis(j->axis.x, j->axis.y, j->axis.z);
    KDL::Joint kj(j->name, KDL::Joint::Fixed);
    switch (j->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        kj = KDL::Joint(j->name, origin.p, origin.M * axis, KDL::Joint::RotAxis);
        break;
      case urdf::Joint::PRISMATIC:
        kj = KDL::Joint(j->name, origin.p, origin.M * axis, KDL::Joint::TransAxis);
        break;
      default: break;
    }
    tree.addSegment(KDL::Segment(child->name, kj, origin), link->name);
    add_children(child, tree);
  }
}

}  // namespace

Expected<RobotProfile> RobotProfile::load(const std::string& profile_path) {
  RobotProfile p;
  try {
    YAML::Node y;
    try {
      y = YAML::LoadFile(profile_path);
    } catch (const YAML::Exception& e) {
      return fail("robot profile " + profile_path + ": " + e.what());
    }
    check_keys(y,
               {"id", "urdf", "base_link", "joints", "velocity_scale", "acceleration_limit_radps2",
                "acceleration_limits", "chains", "neutral", "postures", "camera"},
               "");
    p.id_ = get<std::string>(y, "id", "profile");
    p.base_link_ = get<std::string>(y, "base_link", "profile");
    fs::path urdf = get<std::string>(y, "urdf", "profile");
    if (urdf.is_relative()) urdf = fs::path(profile_path).parent_path() / urdf;
    p.urdf_path_ = urdf.string();
    std::ifstream f(p.urdf_path_);
    if (!f) throw ProfileError("cannot read URDF '" + p.urdf_path_ + "'");
    std::stringstream xml;
    xml << f.rdbuf();
    const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml.str());
    if (!model) throw ProfileError("cannot parse URDF '" + p.urdf_path_ + "'");

    // Every limit is finite and > 0: .inf / .nan from YAML would silently switch a limit off.
    const auto positive_finite = [](double v) { return v > 0 && std::isfinite(v); };
    const double vscale = y["velocity_scale"] ? y["velocity_scale"].as<double>() : 1.0;
    if (!(vscale > 0 && vscale <= 1)) throw ProfileError("velocity_scale must be in (0, 1]");
    const double acc = get<double>(y, "acceleration_limit_radps2", "profile");
    if (!positive_finite(acc))
      throw ProfileError("acceleration_limit_radps2 must be finite and > 0");
    std::map<std::string, double> acc_over;
    if (y["acceleration_limits"])
      acc_over = y["acceleration_limits"].as<std::map<std::string, double>>();
    for (const auto& [joint, a] : acc_over) {
      if (!positive_finite(a)) {
        throw ProfileError("acceleration_limits." + joint + " must be finite and > 0 (is " +
                           std::to_string(a) + ")");
      }
    }

    for (const auto& name : get<std::vector<std::string>>(y, "joints", "profile")) {
      const auto j = model->getJoint(name);
      if (!j) throw ProfileError("joint '" + name + "' is not in the URDF");
      if (j->type != urdf::Joint::REVOLUTE && j->type != urdf::Joint::PRISMATIC) {
        throw ProfileError("joint '" + name + "' is not revolute or prismatic");
      }
      if (!j->limits) throw ProfileError("joint '" + name + "' has no <limit> in the URDF");
      if (p.index(name)) throw ProfileError("joint '" + name + "' listed twice");
      JointInfo info;
      info.name = name;
      info.lower_rad = j->limits->lower;
      info.upper_rad = j->limits->upper;
      info.velocity_radps = j->limits->velocity * vscale;
      if (j->limits->effort > 0) info.effort = j->limits->effort;
      info.acceleration_radps2 = acc;
      if (auto it = acc_over.find(name); it != acc_over.end()) {
        info.acceleration_radps2 = it->second;
        acc_over.erase(it);
      }
      if (!(info.upper_rad > info.lower_rad) || !std::isfinite(info.lower_rad) ||
          !std::isfinite(info.upper_rad) || !positive_finite(info.velocity_radps)) {
        throw ProfileError(
            "joint '" + name +
            "' has empty or infinite limits, or a velocity that is not finite and > 0, "
            "in the URDF");
      }
      p.joints_.push_back(info);
    }
    if (!acc_over.empty())
      throw ProfileError("acceleration_limits: unknown joint '" + acc_over.begin()->first + "'");

    KDL::Tree tree(model->getRoot()->name);
    add_children(model->getRoot(), tree);
    if (y["chains"]) {
      for (const auto& kv : y["chains"]) {
        const auto cname = kv.first.as<std::string>();
        check_keys(kv.second, {"base", "tip"}, "chains." + cname);
        ChainInfo c;
        c.name = cname;
        c.base_link = get<std::string>(kv.second, "base", "chains." + cname);
        c.tip_link = get<std::string>(kv.second, "tip", "chains." + cname);
        if (!tree.getChain(c.base_link, c.tip_link, c.kdl)) {
          throw ProfileError("chains." + cname + ": no chain from '" + c.base_link + "' to '" +
                             c.tip_link + "'");
        }
        for (const auto& seg : c.kdl.segments) {
          if (seg.getJoint().getType() == KDL::Joint::Fixed) continue;
          auto idx = p.index(seg.getJoint().getName());
          if (!idx)
            throw ProfileError("chains." + cname + ": joint '" + seg.getJoint().getName() +
                               "' is not controlled");
          c.joints.push_back(*idx);
        }
        p.chains_[cname] = std::move(c);
      }
    }

    if (y["postures"]) {
      for (const auto& kv : y["postures"]) {
        const auto pname = kv.first.as<std::string>();
        std::vector<double> q(p.joints_.size(), 0.0);
        for (size_t i = 0; i < q.size(); ++i) q[i] = p.joints_[i].clamp(0.0);
        for (const auto& jv : kv.second) {
          const auto jn = jv.first.as<std::string>();
          auto idx = p.index(jn);
          if (!idx) throw ProfileError("postures." + pname + ": unknown joint '" + jn + "'");
          const double v = jv.second.as<double>();
          const JointInfo& ji = p.joints_[*idx];
          if (!std::isfinite(v) || v < ji.lower_rad || v > ji.upper_rad) {
            throw ProfileError("postures." + pname + "." + jn + ": " + std::to_string(v) +
                               " is outside the URDF limits");
          }
          q[*idx] = v;
        }
        p.postures_[pname] = q;
      }
    }
    p.neutral_ = y["neutral"] ? y["neutral"].as<std::string>() : "";
    if (!p.neutral_.empty() && p.postures_.count(p.neutral_) == 0) {
      throw ProfileError("neutral: no posture named '" + p.neutral_ + "'");
    }
    if (y["camera"]) {
      check_keys(y["camera"], {"link", "width", "height", "horizontal_fov_deg"}, "camera");
      p.camera_.link = get<std::string>(y["camera"], "link", "camera");
      if (!model->getLink(p.camera_.link))
        throw ProfileError("camera.link '" + p.camera_.link + "' is not in the URDF");
      if (y["camera"]["width"]) p.camera_.width = y["camera"]["width"].as<int>();
      if (y["camera"]["height"]) p.camera_.height = y["camera"]["height"].as<int>();
      if (y["camera"]["horizontal_fov_deg"])
        p.camera_.horizontal_fov_deg = y["camera"]["horizontal_fov_deg"].as<double>();
    }
  } catch (const ProfileError& e) {
    return fail("robot profile " + profile_path + ": " + e.what());
  } catch (const YAML::Exception& e) {
    return fail("robot profile " + profile_path + ": " + e.what());
  }
  return p;
}

Expected<RobotProfile> RobotProfile::load_by_id(const std::string& id) {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("MIMIC_ROBOTS_DIR"); env != nullptr && *env != '\0')
    dirs.emplace_back(env);
  dirs.emplace_back(MIMIC_SOURCE_ROBOTS_DIR);
  dirs.emplace_back("/usr/share/mimic/robots");
  for (const auto& d : dirs) {
    const fs::path p = d / id / (id + ".yaml");
    if (!d.empty() && fs::exists(p)) return load(p.string());
  }
  return fail("no robot profile '" + id + "' (looked in $MIMIC_ROBOTS_DIR, " +
              std::string(MIMIC_SOURCE_ROBOTS_DIR) + ", /usr/share/mimic/robots)");
}

std::vector<std::string> RobotProfile::joint_names() const {
  std::vector<std::string> out;
  for (const auto& j : joints_) out.push_back(j.name);
  return out;
}

std::optional<size_t> RobotProfile::index(const std::string& joint) const {
  for (size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i].name == joint) return i;
  }
  return std::nullopt;
}

const ChainInfo* RobotProfile::chain(const std::string& name) const {
  auto it = chains_.find(name);
  return it == chains_.end() ? nullptr : &it->second;
}

Expected<std::vector<double>> RobotProfile::posture(const std::string& name) const {
  const std::string& n = name.empty() ? neutral_ : name;
  auto it = postures_.find(n);
  if (it == postures_.end()) return fail("robot " + id_ + " has no posture '" + n + "'");
  return it->second;
}

bool RobotProfile::within_limits(const std::vector<double>& q, double tol) const {
  if (q.size() != joints_.size()) return false;
  for (size_t i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q[i]) || q[i] < joints_[i].lower_rad - tol ||
        q[i] > joints_[i].upper_rad + tol)
      return false;
  }
  return true;
}

}  // namespace mimic::robot_model
