#pragma once
// robot_adapter: the robot end of the pipeline. Follows robot/joint_command (from the safety
// filter) on a simulated robot (MuJoCo or kinematic backend), publishes robot/joint_state at the
// loop rate, the head camera on robot/camera, speaks robot/speech, obeys safety/estop.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mimic/core/runtime.hpp"
#include "mimic/core/ticker.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/robot_adapter/backend.hpp"
#include "mimic/robot_adapter/camera.hpp"
#include "mimic/robot_adapter/logic.hpp"
#include "mimic/robot_adapter/loop_stats.hpp"
#include "mimic/robot_adapter/speech.hpp"
#include "mimic/robot_model/profile.hpp"

namespace mimic::robot_adapter {

struct WalkConfig {
  double timeout_s = 0.2;
  double max_forward_mps = 0.3;
  double max_side_mps = 0.2;
  double max_turn_radps = 1.0;
  template <class V>
  void visit(V& v) {
    v("timeout_s", timeout_s, "no walk_command for this long -> base velocity zero",
      config::Range{0.01, 10});
    v("max_forward_mps", max_forward_mps, "forward/backward speed limit", config::Range{0, 2});
    v("max_side_mps", max_side_mps, "sideways speed limit", config::Range{0, 2});
    v("max_turn_radps", max_turn_radps, "turn rate limit", config::Range{0, 5});
  }
};

struct KinematicConfig {
  double time_constant_s = 0.02;
  template <class V>
  void visit(V& v) {
    v("time_constant_s", time_constant_s,
      "first-order tracking time constant (0 = none; still velocity-limited)", config::Range{0, 5});
  }
};

struct MujocoConfig {
  double timestep_s = 0.002;
  double servo_bandwidth_hz = 12;
  double damping_ratio = 1.0;
  double armature = 0.01;
  bool gravity_compensation = true;
  bool effort_limits = true;
  bool floor_contact = true;
  double base_clearance_m = 0.002;
  std::string mjcf_dump;
  template <class V>
  void visit(V& v) {
    v("timestep_s", timestep_s, "physics step; substeps per control cycle = cycle / timestep",
      config::Range{0.0001, 0.01});
    v("servo_bandwidth_hz", servo_bandwidth_hz,
      "joint position servos: bandwidth; gains from each joint's inertia in the start posture",
      config::Range{0.5, 50});
    v("damping_ratio", damping_ratio, "joint position servos: damping ratio (1 = critical)",
      config::Range{0.1, 5});
    v("armature", armature, "joint armature: reflected rotor inertia (kg m^2)",
      config::Range{0, 10});
    v("gravity_compensation", gravity_compensation,
      "joints hold against gravity ideally (geared servos)");
    v("effort_limits", effort_limits, "actuator torque limited to the URDF effort");
    v("floor_contact", floor_contact,
      "robot shapes collide with the floor (never with each other)");
    v("base_clearance_m", base_clearance_m,
      "legged robot: lowest point above the floor in the start posture; legless: base mounted so "
      "that no posture reaches the floor, plus this",
      config::Range{0, 1});
    v("mjcf_dump", mjcf_dump, "write the generated MJCF model to this file (\"\" = don't)");
  }
};

struct CameraConfig {
  int width = 0;
  int height = 0;
  std::string gl = "auto";
  std::string encoding = "rgb8";
  template <class V>
  void visit(V& v) {
    v("width", width, "image width (0 = the profile's camera mount)", config::Range{0, 4096});
    v("height", height, "image height (0 = the profile's camera mount)", config::Range{0, 4096});
    v("gl", gl, "headless OpenGL: auto (EGL, then OSMesa) | egl | osmesa",
      config::OneOf{{"auto", "egl", "osmesa"}});
    v("encoding", encoding, "robot/camera pixel format", config::OneOf{{"rgb8", "bgr8"}});
  }
};

struct SpeechConfig {
  std::string output = "auto";
  std::string voice = "en";
  int queue_size = 8;
  int max_chars = 500;
  template <class V>
  void visit(V& v) {
    v("output", output, "auto (audio device if present, else WAV files) | audio | wav | off",
      config::OneOf{{"auto", "audio", "wav", "off"}});
    v("voice", voice, "espeak-ng voice when a request names none");
    v("queue_size", queue_size, "requests waiting to be spoken; more are dropped",
      config::Range{1, 1000});
    v("max_chars", max_chars, "longer texts are cut", config::Range{1, 100000});
  }
};

struct Ros2Config {
  std::string ros_namespace;
  std::string controller = "forward_position_controller";
  std::string interface = "forward_command";
  std::vector<std::string> controller_joints;
  std::map<std::string, std::string> joint_names;
  std::string joint_states_topic = "joint_states";
  std::string cmd_vel_topic;
  double state_timeout_s = 0.25;
  double start_timeout_s = 10;
  double time_from_start_s = 0;
  template <class V>
  void visit(V& v) {
    v("namespace", ros_namespace, "ROS 2 namespace of the robot (\"\" = the root, e.g. /robot1)");
    v("controller", controller, "the ros2_control controller that takes the commands");
    v("interface", interface,
      "forward_command (std_msgs/Float64MultiArray on <controller>/commands) | joint_trajectory "
      "(trajectory_msgs/JointTrajectory on <controller>/joint_trajectory)",
      config::OneOf{{"forward_command", "joint_trajectory"}});
    v("controller_joints", controller_joints,
      "the controller's joints in its order (ROS 2 names; empty = every profile joint in the "
      "profile's order)");
    v("joint_names", joint_names,
      "profile joint name -> ROS 2 joint name, where they differ (e.g. {HeadYaw: head_yaw_joint})");
    v("joint_states_topic", joint_states_topic,
      "sensor_msgs/JointState of the robot (joint_state_broadcaster), relative to the namespace");
    v("cmd_vel_topic", cmd_vel_topic,
      "geometry_msgs/Twist for robot/walk_command's base velocity (\"\" = none, e.g. cmd_vel)");
    v("state_timeout_s", state_timeout_s,
      "a commanded joint's position older than this = robot state stale: hold, send nothing",
      config::Range{0.01, 10});
    v("start_timeout_s", start_timeout_s,
      "at start, wait this long for a state with every commanded joint (else a start-up error)",
      config::Range{0.1, 600});
    v("time_from_start_s", time_from_start_s,
      "joint_trajectory: the point's time_from_start (0 = one control period)",
      config::Range{0, 10});
  }
};

struct RobotAdapterConfig {
  std::string backend = "mujoco";
  std::string robot = "nao_v5";
  double rate_hz = 100;
  double command_timeout_s = 0.2;
  double max_command_age_s = 0.1;
  double startup_hold_s = 1.0;
  double velocity_scale = 1.0;
  double acceleration_scale = 1.0;
  double tracking_window_rad = 0.35;
  std::string state_dir;
  double camera_rate_hz = 15;
  std::string speech_dir;
  WalkConfig walk;
  KinematicConfig kinematic;
  MujocoConfig mujoco;
  CameraConfig camera;
  SpeechConfig speech;
  Ros2Config ros2;
  template <class V>
  void visit(V& v) {
    v("backend", backend,
      "mujoco (physics, camera) | kinematic (first-order tracking, no physics) | ros2 (a ROS 2 "
      "ros2_control robot over DDS: section ros2, docs/ros2.md)",
      config::OneOf{{"mujoco", "kinematic", "ros2"}});
    v("robot", robot, "robot profile id (robots/<id>/)",
      config::OneOf{{"nao_v5", "head_2dof", "bimanual"}});
    v("rate_hz", rate_hz, "control loop and robot/joint_state rate", config::Range{10, 1000});
    v("command_timeout_s", command_timeout_s,
      "no valid joint_command for this long (after one arrived) = command source lost: hold",
      config::Range{0.01, 60});
    v("max_command_age_s", max_command_age_s,
      "a joint_command whose publish stamp is older than this on receipt (or missing) is refused, "
      "not executed "
      "(clocks of both machines synchronised; 0 = no age check, e.g. to drive the robot from an "
      "old recording)",
      config::Range{0, 10});
    v("startup_hold_s", startup_hold_s,
      "joint commands are ignored this long after start, so a latched e-stop arrives before any "
      "motion",
      config::Range{0, 10});
    v("velocity_scale", velocity_scale,
      "fraction of the profile's velocity limits the adapter allows", config::Range{0.01, 1});
    v("acceleration_scale", acceleration_scale,
      "fraction of the profile's acceleration limits the adapter allows", config::Range{0.01, 1});
    v("tracking_window_rad", tracking_window_rad,
      "the setpoint brakes instead of running further than this ahead of the measured position (a "
      "blocked or "
      "lagging joint does not wind up a lurch)",
      config::Range{0.01, 10});
    v("state_dir", state_dir,
      "where the e-stop latch is persisted across restarts (\"\" = $MIMIC_STATE_DIR, else "
      "$XDG_STATE_HOME/mimic, else ~/.local/state/mimic)");
    v("camera_rate_hz", camera_rate_hz,
      "head camera frames per second on robot/camera (mujoco; 0 = off)", config::Range{0, 120});
    v("speech_dir", speech_dir,
      "where speech WAV files go when there is no audio device (\"\" = <state dir>/speech: "
      "$MIMIC_STATE_DIR, $XDG_STATE_HOME/mimic or ~/.local/state/mimic); created 0700, never "
      "through a symbolic link");
    v.section("walk", walk, "base velocity from robot/walk_command");
    v.section("kinematic", kinematic, "backend kinematic");
    v.section("mujoco", mujoco, "backend mujoco");
    v.section("camera", camera, "simulated head camera (backend mujoco)");
    v.section("speech", speech, "robot/speech through espeak-ng");
    v.section("ros2", ros2, "backend ros2: the robot's ros2_control topics (docs/ros2.md)");
  }
};

class RobotAdapterNode {
 public:
  static constexpr const char* kName = "robot_adapter";
  static constexpr const char* kDescription =
      "robot_adapter: drives a simulated robot (MuJoCo or kinematic) from robot/joint_command, "
      "publishes "
      "robot/joint_state and the head camera, speaks robot/speech, obeys safety/estop "
      "(components/robot_adapter/README.md).";
  using Config = RobotAdapterConfig;

  // The camera thread publishes through camera_out_: stop it before the writers go.
  ~RobotAdapterNode() { backend_.reset(); }

  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context& ctx);

 private:
  void publish_state(int64_t stamp_wall_ns);
  void publish_frame(const CameraFrame& f);
  void update_status(Context& ctx);
  void report(Context& ctx, bool force);
  void warn_if_commands_expire(int64_t now);

  Config cfg_;
  std::optional<robot_model::RobotProfile> profile_;
  std::unique_ptr<Backend> backend_;
  std::unique_ptr<AdapterLogic> logic_;
  std::optional<EStopStore> store_;
  bool persist_failed_ = false;
  std::unique_ptr<SpeechEngine> speech_;
  const CameraThread* camera_ = nullptr;
  std::unique_ptr<Ticker> ticker_;

  std::unique_ptr<dds::Reader<msg::JointCommand>> joint_cmd_in_;
  std::unique_ptr<dds::Reader<msg::WalkCommand>> walk_in_;
  std::unique_ptr<dds::Reader<msg::PostureRequest>> posture_in_;
  std::unique_ptr<dds::Reader<msg::Speech>> speech_in_;
  std::unique_ptr<dds::Reader<msg::EStop>> estop_in_;
  std::unique_ptr<dds::Writer<msg::JointState>> state_out_;
  std::unique_ptr<dds::Writer<msg::ColorImage>> camera_out_;
  msg::JointState state_msg_;
  msg::ColorImage image_msg_;  // used on the camera thread only

  Samples periods_{1000}, work_{1000};
  int64_t start_wall_ns_ = 0;
  int64_t last_cycle_ns_ = 0;
  uint64_t cycles_ = 0, published_ = 0;
  std::atomic<uint64_t> frames_published_{0};
  int64_t next_report_ns_ = 0;
  bool camera_warned_ = false;
  int64_t writer_silent_since_ns_ =
      0;  // a joint_command writer matched, nothing arrived since (0: no)
  bool silent_writer_warned_ = false;
};

}  // namespace mimic::robot_adapter
