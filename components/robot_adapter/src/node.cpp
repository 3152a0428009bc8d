#include "node.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>

#include "mimic/core/clock.hpp"
#include "mimic/robot_adapter/kinematic_backend.hpp"
#include "mimic/robot_adapter/mujoco_backend.hpp"
#include "mimic/robot_adapter/ros2_backend.hpp"

namespace mimic::robot_adapter {
namespace {

constexpr const char* kJointCommand = "robot/joint_command";
constexpr const char* kWalkCommand = "robot/walk_command";
constexpr const char* kPosture = "robot/posture_request";
constexpr const char* kSpeech = "robot/speech";
constexpr const char* kEStop = "safety/estop";
constexpr const char* kJointState = "robot/joint_state";
constexpr const char* kCamera = "robot/camera";
constexpr int64_t kReportPeriodNs = 100'000'000;

}  // namespace

void RobotAdapterNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  start_wall_ns_ =
      wall_now_ns();  // before the e-stop reader exists: what it receives is newer or history
  auto p = robot_model::RobotProfile::load_by_id(cfg.robot);
  if (!p) throw StartError("robot profile: " + p.error().message);
  profile_.emplace(std::move(*p));
  const auto q0 = profile_->posture();
  if (!q0) throw StartError(q0.error().message);

  auto& dp = ctx.participant();
  // a command older than max_command_age_s also expires in DDS (lifespan; Fast DDS applies it on
  // the reader, Cyclone on the writer: the safety filter's command_lifespan_s)
  joint_cmd_in_ = dp.reader<msg::JointCommand>(
      kJointCommand, dds::Qos::sensor_stream().with_lifespan(cfg.max_command_age_s));
  walk_in_ = dp.reader<msg::WalkCommand>(kWalkCommand, dds::Qos::sensor_stream());
  posture_in_ = dp.reader<msg::PostureRequest>(kPosture, dds::Qos::command());
  speech_in_ = dp.reader<msg::Speech>(kSpeech, dds::Qos::command());
  estop_in_ = dp.reader<msg::EStop>(kEStop, dds::Qos::event_latched());
  state_out_ = dp.writer<msg::JointState>(kJointState, dds::Qos::sensor_stream());

  LogicOptions lo;
  lo.command_timeout_s = cfg.command_timeout_s;
  lo.max_command_age_s = cfg.max_command_age_s;
  lo.startup_hold_s = cfg.startup_hold_s;
  lo.velocity_scale = cfg.velocity_scale;
  lo.acceleration_scale = cfg.acceleration_scale;
  lo.tracking_window_rad = cfg.tracking_window_rad;
  lo.walk_timeout_s = cfg.walk.timeout_s;
  lo.max_forward_mps = cfg.walk.max_forward_mps;
  lo.max_side_mps = cfg.walk.max_side_mps;
  lo.max_turn_radps = cfg.walk.max_turn_radps;
  logic_ = std::make_unique<AdapterLogic>(*profile_, lo);
  // The e-stop latch survives restarts (unreadable state: start latched); either way we start
  // disabled.
  auto store = EStopStore::open(cfg.state_dir, dp.config().topic_namespace + ctx.instance());
  if (!store) throw config::ConfigError(store.error().message);
  store_ = std::move(*store);

  if (cfg.backend == "ros2") {
    Ros2BackendOptions ro;
    ro.ros_namespace = cfg.ros2.ros_namespace;
    ro.controller = cfg.ros2.controller;
    ro.interface = cfg.ros2.interface;
    ro.controller_joints = cfg.ros2.controller_joints;
    ro.joint_names = cfg.ros2.joint_names;
    ro.joint_states_topic = cfg.ros2.joint_states_topic;
    ro.cmd_vel_topic = cfg.ros2.cmd_vel_topic;
    ro.state_timeout_s = cfg.ros2.state_timeout_s;
    ro.start_timeout_s = cfg.ros2.start_timeout_s;
    ro.time_from_start_s = cfg.ros2.time_from_start_s;
    backend_ = std::make_unique<Ros2Backend>(std::move(ro), dp);
    if (cfg.camera_rate_hz > 0) log().info("backend ros2: no simulated camera");
  } else if (cfg.backend == "kinematic") {
    KinematicOptions ko;
    ko.time_constant_s = cfg.kinematic.time_constant_s;
    ko.velocity_scale = cfg.velocity_scale;
    backend_ = std::make_unique<KinematicBackend>(ko);
    if (cfg.camera_rate_hz > 0)
      log().info("backend kinematic: no camera (rendering needs the mujoco backend)");
  } else {
    MujocoOptions mo;
    mo.mjcf.timestep_s = cfg.mujoco.timestep_s;
    mo.servo_bandwidth_hz = cfg.mujoco.servo_bandwidth_hz;
    mo.damping_ratio = cfg.mujoco.damping_ratio;
    mo.mjcf.armature = cfg.mujoco.armature;
    mo.mjcf.effort_limits = cfg.mujoco.effort_limits;
    mo.mjcf.floor_contact = cfg.mujoco.floor_contact;
    mo.mjcf.camera_width = cfg.camera.width;
    mo.mjcf.camera_height = cfg.camera.height;
    mo.gravity_compensation = cfg.mujoco.gravity_compensation;
    mo.base_clearance_m = cfg.mujoco.base_clearance_m;
    mo.camera_rate_hz = cfg.camera_rate_hz;
    mo.gl_api = cfg.camera.gl;
    mo.mjcf_dump_path = cfg.mujoco.mjcf_dump;
    if (cfg.camera_rate_hz > 0 && !profile_->camera().link.empty()) {
      camera_out_ = dp.writer<msg::ColorImage>(kCamera, dds::Qos::video());
      mo.camera_sink = [this](const CameraFrame& f) { publish_frame(f); };
    }
    backend_ = std::make_unique<MujocoBackend>(std::move(mo));
  }
  try {
    backend_->configure(*profile_);
  } catch (const std::exception& e) {
    throw StartError(std::string("backend ") + cfg.backend + ": " + e.what());
  }
  if (auto* rb = dynamic_cast<Ros2Backend*>(backend_.get())) {
    log().info("ros2: commands on {} ({}), robot state from {}", rb->command_topic(),
               cfg.ros2.interface, rb->state_topic());
  }
  if (auto* mb = dynamic_cast<MujocoBackend*>(backend_.get())) {
    camera_ = mb->camera();
    log().info(
        "MuJoCo model of {}: {} bodies, {} joints, {} actuators, timestep {} s ({} rigid URDF "
        "joints: {})",
        profile_->id(), mb->model()->nbody, mb->model()->njnt, mb->model()->nu,
        mb->model()->opt.timestep, mb->mjcf().frozen_joints.size(),
        fmt::join(mb->mjcf().frozen_joints, " "));
  }

  SpeechOptions so;
  so.output = cfg.speech.output;
  so.dir =
      cfg.speech_dir.empty() ? EStopStore::resolve_dir(cfg.state_dir) + "/speech" : cfg.speech_dir;
  so.voice = cfg.speech.voice;
  so.queue_size = static_cast<size_t>(cfg.speech.queue_size);
  so.max_chars = static_cast<size_t>(cfg.speech.max_chars);
  speech_ = std::make_unique<SpeechEngine>(so);

  state_msg_.robot(profile_->id());
  state_msg_.names(profile_->joint_names());
  state_msg_.header().frame_id(profile_->id());
  ticker_ = std::make_unique<Ticker>(seconds_to_ns(1.0 / cfg.rate_hz));
  log().info("robot_adapter: robot {} ({} joints), backend {}, {} Hz", profile_->id(),
             profile_->joints().size(), cfg.backend, cfg.rate_hz);
  report(ctx, true);
}

void RobotAdapterNode::activate(Context& ctx) {
  const auto q0 = *profile_->posture();
  try {
    backend_->activate(q0);  // a real robot: starts from where it is
  } catch (const std::exception& e) {
    throw StartError(std::string("backend ") + cfg_.backend + ": " + e.what());
  }
  logic_->reset(backend_->read_state().positions, mono_now_ns(), start_wall_ns_);
  std::string err;
  const auto st = store_->load_fail_safe(&err);
  if (!err.empty()) log().error("e-stop state unreadable ({}): starting LATCHED", err);
  if (st.latched) {
    logic_->restore_estop(true, st.source, st.reason);
    log().warn(
        "E-STOP latched before this start (by '{}'{}; {}): holding until a reset and an enable",
        st.source, st.reason.empty() ? "" : ": " + st.reason, store_->path());
  }
  log().info("e-stop state {} ({}); motion needs an operator's enable",
             st.latched ? "LATCHED" : "clear", store_->path());
  if (cfg_.backend == "ros2")
    log().info("started where the robot is (its measured joint state)");
  else
    log().info("started in posture '{}'",
               profile_->neutral().empty() ? "zero" : profile_->neutral());
  if (camera_ != nullptr) {
    camera_->wait_started(10000);
    const auto s = camera_->stats();
    if (s.state == "running") {
      log().info("head camera: {}x{} at {} Hz, OpenGL through {}", profile_->camera().width,
                 profile_->camera().height, cfg_.camera_rate_hz, s.gl_api);
    }
  }
  publish_state(wall_now_ns());
  ticker_->start(mono_now_ns() + ticker_->period_ns());
  last_cycle_ns_ = mono_now_ns();
  update_status(ctx);
}

StepResult RobotAdapterNode::step(Context& ctx) {
  if (!ticker_->wait()) return StepResult::running;
  // the state's publish stamp: the instant of the cycle that measured it
  const ClockPair clocks = clock_pair_now();
  const int64_t t0 = clocks.mono_ns;
  const int64_t t0_wall = clocks.wall_ns;
  const int64_t period_ns = t0 - last_cycle_ns_;
  periods_.add(period_ns);
  last_cycle_ns_ = t0;
  ++cycles_;

  const auto& measured = backend_->read_state().positions;
  for (auto& e : estop_in_->take_all()) {
    const auto c = logic_->on_estop(e, measured);
    if (c == EStopLatch::Change::engaged || c == EStopLatch::Change::reset) {
      persist_failed_ = !store_->persist(logic_->estop());
    }
  }
  msg::JointCommand jc;
  while (joint_cmd_in_->take_next(jc)) logic_->on_joint_command(jc, t0, t0_wall);
  warn_if_commands_expire(t0);
  for (auto& w : walk_in_->take_all()) logic_->on_walk_command(w, t0);
  for (auto& p : posture_in_->take_all()) logic_->on_posture_request(p, t0);
  for (auto& s : speech_in_->take_all())
    speech_->say(s.text(), s.language(), s.rate_wpm(), s.header().seq());

  // The logic and the simulation advance by the time that really passed since the previous cycle
  // (a late cycle moves further, the early one after it less), so the simulated time stays the wall
  // time and the motion between two joint_states is the motion over the interval between their
  // stamps, also when the process is starved (a clamp would show a stall as a slow interval and
  // the next one as a spurious acceleration); the setpoint's limits use the same dt.
  const double dt = std::clamp(ns_to_seconds(period_ns), 1e-4, 1.0);
  // a robot that cannot be commanded now (its link is down): hold where it is
  if (!backend_->fault().empty()) logic_->hold_position(measured);
  backend_->write_command(logic_->tick(t0, dt, measured));
  backend_->advance(dt);
  publish_state(t0_wall);
  work_.add(mono_now_ns() - t0);
  update_status(ctx);
  report(ctx, false);
  return StepResult::running;
}

void RobotAdapterNode::deactivate(Context& ctx) {
  report(ctx, true);                     // the last counters, while the camera thread still exists
  camera_ = nullptr;                     // owned by the backend, destroyed by its deactivate()
  if (backend_) backend_->deactivate();  // holds still; stops the camera thread
  speech_.reset();
}

void RobotAdapterNode::publish_state(int64_t stamp_wall_ns) {
  const auto& s = backend_->read_state();
  state_msg_.positions(s.positions);
  state_msg_.velocities(s.velocities);
  state_msg_.efforts(s.efforts);
  state_msg_.header().source_stamp_ns(logic_->applied_source_stamp_ns());
  state_out_->write(state_msg_, stamp_wall_ns);
  ++published_;
}

void RobotAdapterNode::publish_frame(const CameraFrame& f) {
  auto& m = image_msg_;
  m.header().source_stamp_ns(f.stamp_ns);
  m.header().frame_id(profile_->camera().link);
  auto& in = m.intrinsics();
  in.width(static_cast<uint32_t>(f.width));
  in.height(static_cast<uint32_t>(f.height));
  in.fx(f.fx);
  in.fy(f.fy);
  in.cx(f.cx);
  in.cy(f.cy);
  in.distortion_model("");
  m.width(static_cast<uint32_t>(f.width));
  m.height(static_cast<uint32_t>(f.height));
  m.step(static_cast<uint32_t>(f.width * 3));
  m.encoding(cfg_.camera.encoding);
  m.data(f.rgb);
  if (cfg_.camera.encoding == "bgr8") {
    auto& d = m.data();
    for (size_t i = 0; i + 2 < d.size(); i += 3) std::swap(d[i], d[i + 2]);
  }
  camera_out_->write(m);
  frames_published_.fetch_add(1);
}

void RobotAdapterNode::update_status(Context& ctx) {
  uint8_t status = msg::STATUS_OK;
  std::vector<std::string> why;
  const auto raise = [&](uint8_t s, std::string text) {
    status = std::max(status, s);
    why.push_back(std::move(text));
  };
  if (logic_->source_lost()) {
    raise(msg::STATUS_STALE,
          fmt::format("command source lost: no valid {} for {:g} s, holding position",
                      kJointCommand, cfg_.command_timeout_s));
  }
  if (logic_->estopped()) raise(msg::STATUS_DEGRADED, logic_->estop_reason());
  if (const auto f = backend_->fault(); !f.empty()) raise(msg::STATUS_STALE, f + ", holding");
  if (persist_failed_) raise(msg::STATUS_ERROR, "e-stop state not persisted to " + store_->path());
  if (camera_ != nullptr && camera_->failed()) {
    if (!camera_warned_) {
      camera_warned_ = true;
      log().warn("running WITHOUT the head camera: {}", camera_->stats().error);
    }
    raise(msg::STATUS_DEGRADED, "no camera: " + camera_->stats().error);
  }
  if (speech_ && speech_->stats().mode == "failed")
    raise(msg::STATUS_DEGRADED, "no speech: " + speech_->stats().error);
  std::string text;
  for (const auto& w : why) text += (text.empty() ? "" : "; ") + w;
  if (status != ctx.status()) {
    report(ctx, true);  // the counters that explain the change go out with it
    ctx.set_status(status, text);
  } else if (status != msg::STATUS_OK) {
    ctx.set_status(status, text);
  }
}

// A joint_command writer that is matched but none of whose commands ever arrives: with the
// lifespan (max_command_age_s) DDS drops commands that are already that old when they arrive, so
// clocks out of sync by more than that look like silence. Said once, with the likely cause.
void RobotAdapterNode::warn_if_commands_expire(int64_t now) {
  if (silent_writer_warned_ || logic_->counters().commands > 0 ||
      joint_cmd_in_->matched_writers() == 0) {
    writer_silent_since_ns_ = 0;
    return;
  }
  if (writer_silent_since_ns_ == 0) writer_silent_since_ns_ = now;
  if (now - writer_silent_since_ns_ > 3'000'000'000LL) {
    silent_writer_warned_ = true;
    log().warn(
        "a robot/joint_command writer is matched but no command arrived in 3 s; if it is sending, "
        "its "
        "commands are older than max_command_age_s ({:g} s) on arrival and expire in DDS: are the "
        "clocks "
        "of both machines in sync?",
        cfg_.max_command_age_s);
  }
}

void RobotAdapterNode::report(Context& ctx, bool force) {
  const int64_t now = mono_now_ns();
  if (!force && now < next_report_ns_) return;
  next_report_ns_ = now + kReportPeriodNs;
  const auto& c = logic_->counters();
  ctx.set_counter("cycles", cycles_);
  ctx.set_counter("joint_states", published_);
  ctx.set_counter("commands", c.commands);
  ctx.set_counter("commands_applied", c.applied);
  ctx.set_counter("rejected_robot", c.rejected_robot);
  ctx.set_counter("rejected_names", c.rejected_names);
  ctx.set_counter("rejected_size", c.rejected_size);
  ctx.set_counter("rejected_nonfinite", c.rejected_nonfinite);
  ctx.set_counter("rejected_late", c.rejected_late);
  ctx.set_counter("ignored_estop", c.ignored_estop);
  ctx.set_counter("ignored_disabled", c.ignored_disabled);
  ctx.set_counter("ignored_startup", c.ignored_startup);
  ctx.set_counter("position_clips", c.position_clips);
  ctx.set_counter("velocity_clips", c.velocity_clips);
  ctx.set_counter("acceleration_clips", c.acceleration_clips);
  ctx.set_counter("tracking_clips", c.tracking_clips);
  ctx.set_counter("source_lost", c.source_lost);
  ctx.set_counter("postures", c.postures);
  ctx.set_counter("postures_refused", c.postures_refused);
  ctx.set_counter("postures_rejected", c.postures_rejected);
  ctx.set_counter("walk_commands", c.walk_commands);
  ctx.set_counter("walk_rejected", c.walk_rejected);
  ctx.set_counter("walk_clips", c.walk_clips);
  ctx.set_counter("walk_timeouts", c.walk_timeouts);
  ctx.set_counter("estops", c.estops);
  ctx.set_counter("estop_resets", c.estop_resets);
  ctx.set_counter("robot_holds", c.robot_holds);
  for (const auto& [name, value] : backend_->counters()) ctx.set_counter(name, value);
  ctx.set_counter("estop_latched", logic_->estopped() ? 1 : 0);
  ctx.set_counter("enabled", logic_->enabled() ? 1 : 0);
  ctx.set_counter("enables", logic_->estop().enables());
  ctx.set_counter("enables_refused", logic_->estop().refused());
  ctx.set_counter("estop_history_ignored", logic_->estop().history());
  const auto& base = backend_->read_state().base;
  ctx.set_counter("base_distance_mm",
                  static_cast<uint64_t>(std::lround(1000.0 * std::hypot(base.x, base.y))));
  if (ticker_) ctx.set_counter("loop_overruns", ticker_->overruns());
  ctx.set_counter("loop_period_p50_us",
                  static_cast<uint64_t>(std::max<int64_t>(0, periods_.percentile(0.5) / 1000)));
  ctx.set_counter("loop_period_p99_us",
                  static_cast<uint64_t>(std::max<int64_t>(0, periods_.percentile(0.99) / 1000)));
  ctx.set_counter("loop_period_max_us",
                  static_cast<uint64_t>(std::max<int64_t>(0, periods_.max() / 1000)));
  ctx.set_counter("cycle_work_p99_us",
                  static_cast<uint64_t>(std::max<int64_t>(0, work_.percentile(0.99) / 1000)));
  if (camera_ != nullptr) {
    const auto s = camera_->stats();
    ctx.set_counter("camera_running", s.state == "running" ? 1 : 0);
    ctx.set_counter("camera_frames", frames_published_.load());
    ctx.set_counter("camera_replaced", s.replaced);
    ctx.set_counter("camera_render_mean_us", static_cast<uint64_t>(s.render_ms_mean * 1000));
    ctx.set_counter("camera_render_max_us", static_cast<uint64_t>(s.render_ms_max * 1000));
  }
  if (speech_) {
    const auto s = speech_->stats();
    ctx.set_counter("speech_requests", s.requested);
    ctx.set_counter("speech_spoken", s.spoken);
    ctx.set_counter("speech_dropped", s.dropped);
    ctx.set_counter("speech_errors", s.errors);
    ctx.set_counter("speech_files", s.files);
  }
}

}  // namespace mimic::robot_adapter
