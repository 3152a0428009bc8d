#include "mimic/retargeter/body_input.hpp"

#include <cmath>

#include "mimic/msg/all.hpp"
#include "mimic/retargeter/rotations.hpp"

namespace mimic::retargeter {
namespace {
constexpr const char* kNames[kMvnCount] = {"",
                                           "Pelvis",
                                           "L5",
                                           "L3",
                                           "T12",
                                           "T8",
                                           "Neck",
                                           "Head",
                                           "RightShoulder",
                                           "RightUpperArm",
                                           "RightForearm",
                                           "RightHand",
                                           "LeftShoulder",
                                           "LeftUpperArm",
                                           "LeftForearm",
                                           "LeftHand",
                                           "RightUpperLeg",
                                           "RightLowerLeg",
                                           "RightFoot",
                                           "RightToe",
                                           "LeftUpperLeg",
                                           "LeftLowerLeg",
                                           "LeftFoot",
                                           "LeftToe"};

Eigen::Vector3d vec(const msg::Vector3& v) { return {v.x(), v.y(), v.z()}; }

void clear(BodyInput& out) {
  out.segment_valid.fill(false);
  for (auto& p : out.points) p.reset();
  out.left_palm.reset();
  out.right_palm.reset();
  out.has_orientations = false;
  out.confidence = 1.0f;
  out.persons_in_view = 1;
}

std::optional<Eigen::Isometry3d> pose_of(const msg::Pose& p) {
  const auto& q = p.orientation();
  Eigen::Quaterniond r(q.w(), q.x(), q.y(), q.z());
  const Eigen::Vector3d t = vec(p.position());
  if (!t.allFinite() || !r.coeffs().allFinite() || std::abs(r.norm() - 1.0) > 0.01)
    return std::nullopt;
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = r.normalized().toRotationMatrix();
  out.translation() = t;
  return out;
}
}  // namespace

uint32_t mvn_segment_id(std::string_view name) {
  if (name == "Chest") return kT8;
  for (uint32_t i = 1; i < kMvnCount; ++i)
    if (name == kNames[i]) return i;
  return 0;
}
const char* mvn_segment_name(uint32_t id) { return id < kMvnCount ? kNames[id] : ""; }

void decode(const msg::BodyPose& in, BodyInput& out) {
  clear(out);
  out.has_orientations = true;
  for (const auto& s : in.segments()) {
    const uint32_t id = s.id();
    if (id == 0 || id >= kMvnCount) continue;
    const auto& q = s.orientation();
    Eigen::Quaterniond r(q.w(), q.x(), q.y(), q.z());
    const Eigen::Vector3d p = vec(s.position());
    if (!p.allFinite() || !r.coeffs().allFinite() || std::abs(r.norm() - 1.0) > 0.01) continue;
    out.orientation[id] = r.normalized();
    out.position[id] = p;
    out.segment_valid[id] = true;
  }
  auto take = [&](Point pt, uint32_t id) {
    if (out.segment_valid[id]) out.points[static_cast<size_t>(pt)] = out.position[id];
  };
  take(Point::left_shoulder, kLeftUpperArm);
  take(Point::left_elbow, kLeftForearm);
  take(Point::left_wrist, kLeftHand);
  take(Point::right_shoulder, kRightUpperArm);
  take(Point::right_elbow, kRightForearm);
  take(Point::right_wrist, kRightHand);
  take(Point::neck, kNeck);
  take(Point::mid_hip, kPelvis);
  auto palm = [&](uint32_t id) -> std::optional<Eigen::Isometry3d> {
    if (!out.segment_valid[id]) return std::nullopt;
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = out.orientation[id].toRotationMatrix();
    t.translation() = out.position[id];
    return t;
  };
  out.left_palm = palm(kLeftHand);
  out.right_palm = palm(kRightHand);
}

void decode(const msg::Skeleton& in, BodyInput& out, float min_confidence) {
  clear(out);
  out.persons_in_view = in.persons_in_view();
  // joint index of each point in the skeleton's joint set
  struct Ids {
    int ls, le, lw, rs, re, rw, neck, hip;
  };
  Ids ids{-1, -1, -1, -1, -1, -1, -1, -1};
  const std::string& set = in.joint_set();
  if (set == "BODY_25" || set == "BODY_25_HANDS")
    ids = {5, 6, 7, 2, 3, 4, 1, 8};
  else if (set == "MVN_23")
    ids = {kLeftUpperArm - 1, kLeftForearm - 1, kLeftHand - 1, kRightUpperArm - 1,
           kRightForearm - 1, kRightHand - 1,   kNeck - 1,     kPelvis - 1};
  else if (set == "COCO_18")
    ids = {5, 6, 7, 2, 3, 4, 1, -1};
  float min_used = 1.0f;
  auto take = [&](Point pt, int id) {
    if (id < 0) return;
    for (const auto& j : in.joints()) {
      if (static_cast<int>(j.id()) != id) continue;
      const Eigen::Vector3d p = vec(j.position());
      if (!j.present() || !p.allFinite() || !(j.confidence() >= min_confidence)) return;
      out.points[static_cast<size_t>(pt)] = p;
      min_used = std::min(min_used, j.confidence());
      return;
    }
  };
  take(Point::left_shoulder, ids.ls);
  take(Point::left_elbow, ids.le);
  take(Point::left_wrist, ids.lw);
  take(Point::right_shoulder, ids.rs);
  take(Point::right_elbow, ids.re);
  take(Point::right_wrist, ids.rw);
  take(Point::neck, ids.neck);
  take(Point::mid_hip, ids.hip);
  out.confidence = min_used;
  if (in.left_hand_valid()) out.left_palm = pose_of(in.left_hand());
  if (in.right_hand_valid()) out.right_palm = pose_of(in.right_hand());
}

const std::array<RotationPair, 11> kTable1Pairs = {{
    {"LeftShoulder", kT8, kLeftUpperArm},
    {"RightShoulder", kT8, kRightUpperArm},
    {"LeftElbow", kLeftUpperArm, kLeftForearm},
    {"RightElbow", kRightUpperArm, kRightForearm},
    {"LeftKnee", kLeftUpperLeg, kLeftLowerLeg},
    {"RightKnee", kRightUpperLeg, kRightLowerLeg},
    {"LeftHip", kPelvis, kLeftUpperLeg},
    {"RightHip", kPelvis, kRightUpperLeg},
    {"LeftAnkle", kLeftLowerLeg, kLeftFoot},
    {"RightAnkle", kRightLowerLeg, kRightFoot},
    {"Neck", kT8, kHead},
}};

const std::array<std::string, kFeatureCount>& feature_names() {
  static const auto names = [] {
    std::array<std::string, kFeatureCount> n;
    for (size_t i = 0; i < kTable1Pairs.size(); ++i)
      for (size_t a = 0; a < 3; ++a)
        n[i * 3 + a] = std::string(kTable1Pairs[i].name) + "." + "xyz"[a];
    return n;
  }();
  return names;
}

int feature_index(std::string_view name) {
  const auto& n = feature_names();
  for (size_t i = 0; i < n.size(); ++i)
    if (n[i] == name) return static_cast<int>(i);
  return -1;
}

bool compute_features(const BodyInput& in, std::array<double, kFeatureCount>& out) {
  bool all = true;
  for (size_t i = 0; i < kTable1Pairs.size(); ++i) {
    const auto& p = kTable1Pairs[i];
    if (!in.has_orientations || !in.segment_valid[p.parent] || !in.segment_valid[p.child]) {
      out[i * 3] = out[i * 3 + 1] = out[i * 3 + 2] = std::nan("");
      all = false;
      continue;
    }
    const Euler e = euler_xyz(relative_rotation(in.orientation[p.parent], in.orientation[p.child]));
    out[i * 3] = e.x;
    out[i * 3 + 1] = e.y;
    out[i * 3 + 2] = e.z;
  }
  return all;
}

}  // namespace mimic::retargeter
