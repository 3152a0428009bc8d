#pragma once
// The operator's body as the mappings read it, decoded once per sample from operator/body_pose
// (MVN segments: orientations and positions) or operator/skeleton (3D joint positions only).
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace mimic::msg {
class BodyPose;
class Skeleton;
}  // namespace mimic::msg

namespace mimic::retargeter {

// MVN segment ids (1-based, as in BodyPose.segments[].id and idl/body.idl).
enum Mvn : uint32_t {
  kPelvis = 1,
  kL5,
  kL3,
  kT12,
  kT8,
  kNeck,
  kHead,
  kRightShoulder,
  kRightUpperArm,
  kRightForearm,
  kRightHand,
  kLeftShoulder,
  kLeftUpperArm,
  kLeftForearm,
  kLeftHand,
  kRightUpperLeg,
  kRightLowerLeg,
  kRightFoot,
  kRightToe,
  kLeftUpperLeg,
  kLeftLowerLeg,
  kLeftFoot,
  kLeftToe,
  kMvnCount = 24
};
// MVN segment id of a name ("LeftUpperArm"; seed 000 Table 1's "Chest" is T8); 0 if unknown.
uint32_t mvn_segment_id(std::string_view name);
const char* mvn_segment_name(uint32_t id);

// Body points the geometric mappings use, in the input's frame.
enum class Point {
  left_shoulder,
  left_elbow,
  left_wrist,
  right_shoulder,
  right_elbow,
  right_wrist,
  neck,
  mid_hip,
  count
};

struct BodyInput {
  bool has_orientations = false;                          // body_pose: yes; skeleton: no
  std::array<Eigen::Quaterniond, kMvnCount> orientation;  // index = MVN id
  std::array<Eigen::Vector3d, kMvnCount> position;
  std::array<bool, kMvnCount> segment_valid{};
  std::array<std::optional<Eigen::Vector3d>, static_cast<size_t>(Point::count)> points;
  std::optional<Eigen::Isometry3d> left_palm,
      right_palm;  // hand frames (skeleton) or hand segments
  float confidence = 1.0f;
  uint32_t persons_in_view = 1;
  const std::optional<Eigen::Vector3d>& point(Point p) const {
    return points[static_cast<size_t>(p)];
  }
};

// Decoders. They never throw: non-finite or non-unit data marks the segment / point invalid.
// min_confidence: skeleton joints below it are treated as absent.
void decode(const msg::BodyPose& in, BodyInput& out);
void decode(const msg::Skeleton& in, BodyInput& out, float min_confidence = 0.0f);

// The relative rotations of seed 000 Table 1, as Euler angles (x, y, z) of q_parent^-1 q_child:
// 11 pairs x 3 = 33 named features "<pair>.<axis>" (e.g. "LeftElbow.y"); the learned mapping's
// inputs are chosen from these names.
struct RotationPair {
  const char* name;
  uint32_t parent;
  uint32_t child;
};
extern const std::array<RotationPair, 11> kTable1Pairs;
constexpr size_t kFeatureCount = 33;
const std::array<std::string, kFeatureCount>& feature_names();
// Fills the 33 features; false (and NaN features) when a needed segment is invalid.
bool compute_features(const BodyInput& in, std::array<double, kFeatureCount>& out);
int feature_index(std::string_view name);  // -1 if unknown

}  // namespace mimic::retargeter
