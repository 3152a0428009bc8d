#pragma once
// A robot, as mimic knows it: a profile file (robots/<id>/<id>.yaml) plus its URDF. Joint limits
// and velocities are read from the URDF, never retyped; the profile adds what a URDF lacks
// (acceleration limits, the controlled joints and their order, kinematic chains, postures, camera).
#include <kdl/chain.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::robot_model {

struct JointInfo {
  std::string name;
  double lower_rad = 0;
  double upper_rad = 0;
  double velocity_radps = 0;       // URDF velocity x profile velocity_scale
  double acceleration_radps2 = 0;  // from the profile
  std::optional<double> effort;
  double range() const { return upper_rad - lower_rad; }
  double clamp(double q) const {
    return q < lower_rad ? lower_rad : (q > upper_rad ? upper_rad : q);
  }
};

struct ChainInfo {
  std::string name, base_link, tip_link;
  KDL::Chain kdl;              // built from the URDF
  std::vector<size_t> joints;  // index in RobotProfile::joints() of each KDL chain joint
};

struct CameraMount {
  std::string link;
  int width = 640;
  int height = 480;
  double horizontal_fov_deg = 60;
};

class RobotProfile {
 public:
  // Loads robots/<id>/<id>.yaml (the URDF path is relative to the profile file).
  static Expected<RobotProfile> load(const std::string& profile_path);
  // Finds a shipped profile by id ("nao_v5") under $MIMIC_ROBOTS_DIR, else the source tree's
  // robots/.
  static Expected<RobotProfile> load_by_id(const std::string& id);

  const std::string& id() const { return id_; }
  const std::string& urdf_path() const { return urdf_path_; }
  const std::string& base_link() const { return base_link_; }
  const std::vector<JointInfo>& joints() const { return joints_; }
  std::vector<std::string> joint_names() const;
  std::optional<size_t> index(const std::string& joint) const;
  const std::map<std::string, ChainInfo>& chains() const { return chains_; }
  const ChainInfo* chain(const std::string& name) const;
  const std::map<std::string, std::vector<double>>& postures() const { return postures_; }
  // A posture by name (in joint order), or the neutral posture for "".
  Expected<std::vector<double>> posture(const std::string& name = "") const;
  const std::string& neutral() const { return neutral_; }
  const CameraMount& camera() const { return camera_; }

  // True when every value is finite and within [lower - tol, upper + tol].
  bool within_limits(const std::vector<double>& q, double tol = 0.0) const;

 private:
  std::string id_, urdf_path_, base_link_, neutral_;
  std::vector<JointInfo> joints_;
  std::map<std::string, ChainInfo> chains_;
  std::map<std::string, std::vector<double>> postures_;
  CameraMount camera_;
};

}  // namespace mimic::robot_model
