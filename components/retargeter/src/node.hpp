#pragma once
// retargeter node: operator/body_pose or operator/skeleton (+ operator/headset, operator/gamepad,
// robot/joint_state, robot/mode_request) -> robot/joint_target, robot/walk_target,
// robot/hand_target. DDS wiring and modes; the mappings are in the logic library.
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "mimic/core/log.hpp"
#include "mimic/core/runtime.hpp"
#include "mimic/core/step_driver.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/retargeter/modes.hpp"
#include "mimic/retargeter/retargeter.hpp"
#include "mimic/retargeter/walking.hpp"

namespace mimic::retargeter {

struct HeadsetOptions {
  bool enabled = true;
  double stale_s = 0.5;
  bool relative_yaw = true;
  template <class V>
  void visit(V& v) {
    v("enabled", enabled,
      "drive the head joints from operator/headset when it is fresh (overrides body_pose)");
    v("stale_s", stale_s, "a headset sample older than this is ignored", config::Range{0.01, 10});
    v("relative_yaw", relative_yaw,
      "yaw relative to where the operator faced when the mode started");
  }
};

struct GamepadOptions {
  bool enabled = true;
  double stale_s = 0.5;
  int pad_id = -1;
  template <class V>
  void visit(V& v) {
    v("enabled", enabled,
      "read operator/gamepad: mode buttons, walking sticks, postures, wrists and hands");
    v("stale_s", stale_s, "a pad silent this long is released (sticks 0, no buttons)",
      config::Range{0.01, 10});
    v("pad_id", pad_id,
      "GamepadState.pad_id to follow (-1 = the most recently active connected pad)",
      config::Range{-1, 1e9});
  }
};

struct RetargeterConfig {
  std::string robot = "nao_v5";
  std::string mapping_file;
  std::string input = "body_pose";
  std::string initial_mode = "full_body";
  double blend_time_s = 1.0;
  double rate_hz = 50;
  double state_stale_s = 0.5;
  double input_gap_s = 0.5;
  std::string step_thread = "dds";
  HeadsetOptions headset;
  GamepadOptions gamepad;
  template <class V>
  void visit(V& v) {
    v("robot", robot, "robot profile id (robots/<id>/<id>.yaml)");
    v("mapping_file", mapping_file,
      "per-joint mapping file (\"\" = robots/<id>/retarget.yaml; docs/retargeting.md)");
    v("input", input,
      "body input that drives full-body mode: body_pose (MVN) | skeleton (3D joints) | none",
      config::OneOf{{"body_pose", "skeleton", "none"}});
    v("initial_mode", initial_mode,
      "mode at start: idle | gamepad | full_body (gamepad buttons switch later)",
      config::OneOf{{"idle", "gamepad", "full_body"}});
    v("blend_time_s", blend_time_s,
      "entering a mode or a posture blends from the robot's state over this time",
      config::Range{0, 30});
    v("rate_hz", rate_hz,
      "publishing rate when no body input drives it (gamepad mode, postures, headset only)",
      config::Range{1, 1000});
    v("state_stale_s", state_stale_s,
      "robot/joint_state older than this is not used as a blend start", config::Range{0.01, 60});
    v("input_gap_s", input_gap_s,
      "body input resuming after a gap this long blends again from the robot's state",
      config::Range{0.01, 60});
    v("step_thread", step_thread,
      "where a body sample's step runs: dds = on the DDS delivery thread that brought it (no "
      "wake-up hand-off; the step is bounded and never blocks), node = the listener wakes the "
      "node's thread (docs/latency.md)",
      step_thread_choices());
    v.section("headset", headset, "operator/headset");
    v.section("gamepad", gamepad, "operator/gamepad");
  }
};

class RetargeterNode {
 public:
  static constexpr const char* kName = "retargeter";
  static constexpr const char* kDescription =
      "retargeter: operator motion (MVN body pose or 3D skeleton, headset, gamepad) -> robot joint "
      "targets, "
      "walking and hand targets, by per-joint mappings (docs/retargeting.md).";
  using Config = RetargeterConfig;

  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context& ctx);

 private:
  void read_state(int64_t now);
  void read_gamepad(int64_t now);
  void enter_mode(Mode m, int64_t now, const std::string& why);
  void start_posture(const std::string& posture, int64_t now);
  std::vector<double> blend_start() const;
  void process_body(const BodyInput& in, int64_t source_stamp, int64_t now);
  void publish_joints(int64_t source_stamp, float confidence, uint32_t persons);
  void publish_walk(const Walk& w, int64_t source_stamp);
  void publish_hands(int64_t source_stamp);
  void tick(int64_t now);
  void report(Context& ctx);
  int64_t work(Context& ctx);  // one step (on the node thread or a DDS delivery thread)

  Config cfg_;
  std::optional<robot_model::RobotProfile> profile_;
  std::unique_ptr<Retargeter> retargeter_;
  std::optional<ModeMachine> modes_;
  std::optional<WalkFromBody> walk_;
  Blend blend_;
  Targets targets_;
  std::vector<double> last_out_;
  std::vector<uint8_t> ever_set_;
  std::optional<std::vector<double>> posture_;
  std::string posture_name_;

  std::unique_ptr<dds::Reader<msg::BodyPose>> body_in_;
  std::unique_ptr<dds::Reader<msg::Skeleton>> skeleton_in_;
  std::unique_ptr<dds::Reader<msg::HeadsetPose>> headset_in_;
  std::unique_ptr<dds::Reader<msg::GamepadState>> gamepad_in_;
  std::unique_ptr<dds::Reader<msg::JointState>> state_in_;
  std::unique_ptr<dds::Reader<msg::ModeRequest>> mode_in_;
  std::unique_ptr<dds::Writer<msg::JointTarget>> target_out_;
  std::unique_ptr<dds::Writer<msg::WalkCommand>> walk_out_;
  std::unique_ptr<dds::Writer<msg::HandTarget>> hand_out_;
  // Runs the step when a body sample, gamepad or mode request arrives (cfg.step_thread), and at
  // rate_hz for the modes no body sample drives.
  StepDriver driver_;

  msg::JointTarget target_msg_;
  msg::WalkCommand walk_msg_;
  msg::HandTarget hand_msg_;
  msg::BodyPose body_msg_;
  msg::Skeleton skeleton_msg_;
  BodyInput body_;

  std::vector<double> state_q_;
  int64_t state_at_ = 0;
  std::optional<Eigen::Quaterniond> headset_q_, headset_ref_;
  int64_t headset_at_ = 0;
  std::map<uint32_t, std::pair<msg::GamepadState, int64_t>> pads_;
  std::optional<GamepadInput> pad_;
  int64_t pad_source_stamp_ = 0;
  int64_t last_pad_map_ = 0;
  int64_t last_body_stamp_ = 0;
  int64_t last_body_at_ = 0;
  bool blend_armed_ = false;  // blend at the next body sample (mode entry, input resumed)
  int64_t last_walk_at_ = 0;
  int64_t next_tick_ = 0;
  int64_t next_report_ = 0;

  uint64_t published_ = 0, walk_published_ = 0, mode_changes_ = 0, bad_input_ = 0,
           state_mismatch_ = 0;
  RateLimit bad_log_{2.0};
};

}  // namespace mimic::retargeter
