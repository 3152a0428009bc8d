#pragma once
// Per-robot, per-joint mappings from operator input to joint targets, read from a YAML mapping
// file (robots/<id>/retarget.yaml; docs/retargeting.md). Each joint has one source per input kind:
//   rotation        relative rotation parent -> child (seed 000 Table 1, seed 001 eq. 1), one Euler
//                   angle of it (seed 001 eq. 2)                              [body_pose]
//   arm             geometric arm angle from shoulder/elbow/hand positions (seed 002) [body_pose,
//   skeleton] headset         yaw / pitch / roll of the headset orientation (seed 002 Table 3)
//   [headset] stick_rate      a gamepad axis integrated as a joint velocity (wrist yaw) [gamepad]
//   trigger         a gamepad trigger as a position between the joint limits (hand)  [gamepad]
//   ankle_parallel  ankle from hip and knee so the feet stay parallel (seed 000)  [derived]
//   copy            the value of another joint (NAO RHipYawPitch = LHipYawPitch)  [derived]
//   learned         a per-joint MLP from the calibration (seed 000)             [body_pose]
// then scale, offset, deadband (minimum movement) and a clip to the URDF limits (JointMap).
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/retargeter/arm_geometry.hpp"
#include "mimic/retargeter/joint_map.hpp"

namespace mimic::robot_model {
class RobotProfile;
}

namespace mimic::retargeter {

enum class SourceKind {
  rotation,
  arm,
  headset,
  stick_rate,
  trigger,
  ankle_parallel,
  copy,
  learned
};
enum class ArmAngle { shoulder_pitch, shoulder_roll, elbow_yaw, elbow_roll };

struct JointSource {
  SourceKind kind = SourceKind::rotation;
  // rotation
  uint32_t parent = 0, child = 0;  // MVN segment ids
  int axis = 0;                    // 0 x, 1 y, 2 z (rotation); 0 roll, 1 pitch, 2 yaw (headset)
  // arm / ankle_parallel
  Side side = Side::left;
  ArmAngle arm_angle = ArmAngle::shoulder_pitch;
  bool ankle_pitch = true;  // ankle_parallel: pitch (from hip+knee pitch) or roll (from hip roll)
  // stick_rate / trigger
  std::string gamepad_axis;  // left_x, left_y, right_x, right_y, left_trigger, right_trigger
  double rate_radps = 1.0;
  bool invert = false;  // trigger: 1 - value
  // copy
  std::string copy_of;
  ScaleClip map;  // limits filled from the profile
};

struct WalkParams {
  bool from_body = true;  // full-body mode: walk from the pelvis displacement (seed 001)
  double window_s = 0.1;  // displacement measured over this window (seed 001: consecutive samples)
  double velocity_scale = 40.0;  // seed 001: V_fwd, V_side x 40 (normalised walk speed per m/s)
  double turn_scale = 20.0;      // seed 001: bodyRot x 20 (per rad of heading change per 10 ms)
  double min_normalised = 0.1;   // minimum movement threshold (normalised units)
  double max_forward_mps = 0.1;  // speed at normalised 1 (NAO walk engine, ~0.1 m/s)
  double max_side_mps = 0.05;
  double max_turn_radps = 0.5;
  double area_radius_m =
      1.0;  // full-body mode: the robot stays within this distance of where it started
  double stick_deadzone = 0.15;  // gamepad mode
};

struct HandParams {
  bool enabled = false;
  std::string left_chain = "left_arm", right_chain = "right_arm";
  double position_scale = 1.0;  // robot metres per operator metre
  bool orientation = true;      // follow the palm orientation (seed 003); false: position only
  double max_position_error_m = 0.01;
};

struct Mapping {
  std::string robot;
  std::map<std::string, JointSource> body_pose, skeleton, headset, gamepad, derived;
  WalkParams walk;
  HandParams hands;
  std::string model_file;       // learned mapping (joints with source learned)
  float min_confidence = 0.5f;  // skeleton joints below this are absent
  std::map<std::string, std::string> posture_buttons{
      {"dpad_up", "stand"}, {"dpad_down", "sit"}, {"dpad_left", "crouch"}};
};

// Loads and validates a mapping file against a profile: unknown keys, unknown joints, segments,
// axes or kinds are errors that name the key.
Expected<Mapping> load_mapping(const std::string& path, const robot_model::RobotProfile& profile);
// robots/<id>/retarget.yaml next to the profile.
std::string default_mapping_path(const robot_model::RobotProfile& profile);

}  // namespace mimic::retargeter
