#include "human_model.hpp"

#include <algorithm>
#include <cmath>

namespace mimic::sim_operator {
namespace {
constexpr double kDeg = M_PI / 180.0;
using Eigen::AngleAxisd;
using Eigen::Quaterniond;
using Eigen::Vector3d;
Quaterniond rx(double a) { return Quaterniond(AngleAxisd(a, Vector3d::UnitX())); }
Quaterniond ry(double a) { return Quaterniond(AngleAxisd(a, Vector3d::UnitY())); }
Quaterniond rz(double a) { return Quaterniond(AngleAxisd(a, Vector3d::UnitZ())); }
// NAO angles of the human rest pose (arms and legs hanging straight)
double rest(const std::string& j) {
  if (j == "LShoulderPitch" || j == "RShoulderPitch") return M_PI / 2;
  return 0.0;
}
}  // namespace

HumanModel::HumanModel(HumanParams p, const std::vector<std::string>& robot_joints)
    : p_(p), names_(robot_joints), rng_(p.seed), lag_now_(p.lag_s) {
  std::uniform_real_distribution<double> g(1.0 - p.amplitude_error, 1.0 + p.amplitude_error);
  std::normal_distribution<double> o(0.0, p.offset_deg * kDeg);
  for (size_t i = 0; i < names_.size(); ++i) {
    gain_.push_back(g(rng_));
    offset_.push_back(o(rng_));
  }
}

void HumanModel::new_repetition() {
  std::uniform_real_distribution<double> j(-p_.lag_jitter_s, p_.lag_jitter_s);
  lag_now_ = std::max(0.0, p_.lag_s + j(rng_));
}

void HumanModel::observe(double t_s, const std::vector<double>& q) {
  if (q.size() != names_.size()) return;
  for (double v : q)
    if (!std::isfinite(v)) return;
  history_.emplace_back(t_s, q);
  while (history_.size() > 2 && history_.front().first < t_s - 5.0) history_.pop_front();
}

double HumanModel::angle(const char* joint, const std::vector<double>& q) {
  for (size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == joint)
      return gain_[i] * (q[i] - rest(names_[i])) + offset_[i] + p_.noise_deg * kDeg * noise_(rng_);
  }
  return 0.0;
}

bool HumanModel::pose(double t_s, std::array<SegmentOut, 23>& out) {
  if (history_.empty()) return false;
  // the robot's joints lag_now_ ago (linear interpolation in the history)
  const double t = t_s - lag_now_;
  std::vector<double> q = history_.front().second;
  for (size_t k = 1; k < history_.size(); ++k) {
    if (history_[k].first >= t) {
      const auto& [t0, q0] = history_[k - 1];
      const auto& [t1, q1] = history_[k];
      const double a = t1 > t0 ? std::clamp((t - t0) / (t1 - t0), 0.0, 1.0) : 1.0;
      for (size_t i = 0; i < q.size(); ++i) q[i] = q0[i] + a * (q1[i] - q0[i]);
      break;
    }
    if (k + 1 == history_.size()) q = history_.back().second;
  }
  const double s = p_.height_m / 1.75;  // segment lengths of a 1.75 m person, scaled
  const Quaterniond world = rz(p_.heading_deg * kDeg);
  const Vector3d down(0, 0, -1);
  auto seg = [&](int id, const Vector3d& pos, const Quaterniond& r) {
    out[static_cast<size_t>(id - 1)] = {pos, r.normalized()};
  };
  const Vector3d pelvis_p(0.4, -0.2, 0.95 * s);
  const Quaterniond pelvis = world;
  const Quaterniond chest = world;
  seg(1, pelvis_p, pelvis);
  seg(2, pelvis_p + world * Vector3d(0, 0, 0.10 * s), chest);
  seg(3, pelvis_p + world * Vector3d(0, 0, 0.20 * s), chest);
  seg(4, pelvis_p + world * Vector3d(0, 0, 0.30 * s), chest);
  seg(5, pelvis_p + world * Vector3d(0, 0, 0.38 * s), chest);
  const Vector3d neck_p = pelvis_p + world * Vector3d(0, 0, 0.55 * s);
  seg(6, neck_p, chest);
  const Quaterniond head = chest * rz(angle("HeadYaw", q)) * ry(angle("HeadPitch", q));
  seg(7, neck_p + world * Vector3d(0, 0, 0.10 * s), head);
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    const double m = left ? 1.0 : -1.0;
    const std::string P = left ? "L" : "R";
    const int shoulder_id = left ? 12 : 8, upper_id = left ? 13 : 9, fore_id = left ? 14 : 10,
              hand_id = left ? 15 : 11;
    const Vector3d shoulder_p = neck_p + world * Vector3d(0, m * 0.19 * s, -0.05 * s);
    seg(shoulder_id, neck_p + world * Vector3d(0, m * 0.05 * s, -0.03 * s), chest);
    // shoulder: pitch about y, abduction about x (NAO roll; mirrored for the right arm)
    const Quaterniond upper = chest * ry(angle((P + "ShoulderPitch").c_str(), q)) *
                              rx(angle((P + "ShoulderRoll").c_str(), q));
    seg(upper_id, shoulder_p, upper);
    const Vector3d elbow_p = shoulder_p + upper * (0.30 * s * down);
    // elbow: twist about the upper arm, then bend (NAO elbow roll is negative for the left arm)
    const Quaterniond fore = upper * rz(angle((P + "ElbowYaw").c_str(), q)) *
                             ry(m * angle((P + "ElbowRoll").c_str(), q));
    seg(fore_id, elbow_p, fore);
    const Vector3d wrist_p = elbow_p + fore * (0.27 * s * down);
    seg(hand_id, wrist_p, fore * rz(angle((P + "WristYaw").c_str(), q)));
    // legs
    const int thigh_id = left ? 20 : 16, shank_id = left ? 21 : 17, foot_id = left ? 22 : 18,
              toe_id = left ? 23 : 19;
    const Vector3d hip_p = pelvis_p + world * Vector3d(0, m * 0.09 * s, 0);
    const Quaterniond thigh =
        pelvis * ry(angle((P + "HipPitch").c_str(), q)) * rx(angle((P + "HipRoll").c_str(), q));
    seg(thigh_id, hip_p, thigh);
    const Vector3d knee_p = hip_p + thigh * (0.45 * s * down);
    const Quaterniond shank = thigh * ry(angle((P + "KneePitch").c_str(), q));
    seg(shank_id, knee_p, shank);
    const Vector3d ankle_p = knee_p + shank * (0.43 * s * down);
    const Quaterniond foot =
        shank * ry(angle((P + "AnklePitch").c_str(), q)) * rx(angle((P + "AnkleRoll").c_str(), q));
    seg(foot_id, ankle_p, foot);
    seg(toe_id, ankle_p + foot * Vector3d(0.15 * s, 0, -0.05 * s), foot);
  }
  return true;
}

}  // namespace mimic::sim_operator
