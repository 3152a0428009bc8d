// retargeter node: DDS wiring, modes, blending. The mappings live in the logic library.
#include "node.hpp"

#include <algorithm>
#include <cmath>

#include "learned.hpp"
#include "mimic/core/clock.hpp"

namespace mimic::retargeter {
namespace {
constexpr int64_t kSecond = 1'000'000'000;
}  // namespace

void RetargeterNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  auto profile = robot_model::RobotProfile::load_by_id(cfg.robot);
  if (!profile) throw config::ConfigError("robot: " + profile.error().message);
  profile_ = std::move(*profile);
  const std::string path =
      cfg.mapping_file.empty() ? default_mapping_path(*profile_) : cfg.mapping_file;
  auto mapping = load_mapping(path, *profile_);
  if (!mapping) throw config::ConfigError("mapping_file: " + mapping.error().message);
  std::unique_ptr<LearnedJoints> learned;
  if (!mapping->model_file.empty()) {
    auto l = load_learned(mapping->model_file, profile_->id());
    if (!l) throw config::ConfigError("mapping_file: " + l.error().message);
    learned = std::move(*l);
    log().info("retargeter: learned mapping {} ({} joints)", mapping->model_file,
               learned->joints().size());
  }
  try {
    retargeter_ = std::make_unique<Retargeter>(*profile_, std::move(*mapping), std::move(learned));
  } catch (const std::exception& e) {
    throw config::ConfigError(std::string("mapping_file: ") + e.what());
  }
  modes_.emplace(*mode_from_name(cfg.initial_mode));
  walk_.emplace(retargeter_->mapping().walk);
  const size_t n = profile_->joints().size();
  targets_.reset(n);
  ever_set_.assign(n, 0);
  auto neutral =
      profile_->posture();  // a profile without a neutral posture is a config error, not UB
  if (!neutral) throw config::ConfigError("robot: " + neutral.error().message);
  last_out_ = std::move(*neutral);
  state_q_.assign(n, std::nan(""));

  auto& p = ctx.participant();
  if (cfg.input == "body_pose")
    body_in_ = p.reader<msg::BodyPose>("operator/body_pose", dds::Qos::sensor_stream());
  if (cfg.input == "skeleton")
    skeleton_in_ = p.reader<msg::Skeleton>("operator/skeleton", dds::Qos::sensor_stream());
  if (cfg.headset.enabled)
    headset_in_ = p.reader<msg::HeadsetPose>("operator/headset", dds::Qos::sensor_stream());
  if (cfg.gamepad.enabled)
    gamepad_in_ = p.reader<msg::GamepadState>("operator/gamepad", dds::Qos::sensor_stream());
  state_in_ = p.reader<msg::JointState>("robot/joint_state", dds::Qos::sensor_stream());
  mode_in_ = p.reader<msg::ModeRequest>("robot/mode_request", dds::Qos::command());
  target_out_ = p.writer<msg::JointTarget>("robot/joint_target", dds::Qos::sensor_stream());
  walk_out_ = p.writer<msg::WalkCommand>("robot/walk_target", dds::Qos::sensor_stream());
  hand_out_ = p.writer<msg::HandTarget>("robot/hand_target", dds::Qos::sensor_stream());
  driver_.configure(ctx.gate(), parse_step_thread(cfg.step_thread),
                    [this, &ctx] { return work(ctx); });
  if (body_in_) driver_.attach(*body_in_);
  if (skeleton_in_) driver_.attach(*skeleton_in_);
  if (gamepad_in_) driver_.attach(*gamepad_in_);
  driver_.attach(*mode_in_);
  target_msg_.robot(profile_->id());
  walk_msg_.robot(profile_->id());
  hand_msg_.robot(profile_->id());
  hand_msg_.header().frame_id(profile_->base_link());
  log().info("retargeter: robot {} ({} joints), mapping {}, input {}, initial mode {}",
             profile_->id(), n, path, cfg.input, cfg.initial_mode);
}

void RetargeterNode::activate(Context&) {
  const int64_t now = mono_now_ns();
  enter_mode(modes_->mode(), now, "start");
  next_tick_ = now;
}

std::vector<double> RetargeterNode::blend_start() const {
  // the robot's measured state when fresh, else what was last commanded
  std::vector<double> from = last_out_;
  if (state_at_ != 0 && mono_now_ns() - state_at_ < seconds_to_ns(cfg_.state_stale_s)) {
    for (size_t i = 0; i < from.size(); ++i)
      if (std::isfinite(state_q_[i])) from[i] = state_q_[i];
  }
  return from;
}

void RetargeterNode::enter_mode(Mode m, int64_t now, const std::string& why) {
  ++mode_changes_;
  const auto from = blend_start();
  blend_.start(from, now, cfg_.blend_time_s);
  blend_armed_ = true;
  retargeter_->set_current(from);
  retargeter_->reset_deadbands();
  walk_->reset();
  headset_ref_.reset();
  posture_.reset();
  retargeter_->stop_hands();
  if (m == Mode::full_body) retargeter_->start_hands(from);
  if (m == Mode::gamepad) start_posture(profile_->neutral(), now);
  if (m != Mode::full_body && m != Mode::gamepad) publish_walk({}, 0);
  log().info("retargeter: mode {} ({})", mode_name(m), why);
}

void RetargeterNode::start_posture(const std::string& posture, int64_t now) {
  auto q = profile_->posture(posture);
  if (!q) {
    log().warn("retargeter: {}", q.error().message);
    return;
  }
  posture_ = *q;
  posture_name_ = posture;
  blend_.start(blend_start(), now, cfg_.blend_time_s);
  log().info("retargeter: posture {}", posture);
}

void RetargeterNode::read_state(int64_t now) {
  msg::JointState s;
  bool got = false;
  while (state_in_->take_next(s)) got = true;
  if (!got) return;
  if (s.robot() != profile_->id() || s.names().size() != s.positions().size()) {
    ++state_mismatch_;
    return;
  }
  for (size_t k = 0; k < s.names().size(); ++k) {
    if (auto idx = profile_->index(s.names()[k])) state_q_[*idx] = s.positions()[k];
  }
  state_at_ = now;
}

void RetargeterNode::read_gamepad(int64_t now) {
  if (!gamepad_in_) return;
  msg::GamepadState g;
  while (gamepad_in_->take_next(g)) pads_[g.pad_id()] = {g, now};
  // the pad to follow: configured, else the most recent connected one
  const msg::GamepadState* best = nullptr;
  int64_t best_at = 0;
  for (auto& [id, entry] : pads_) {
    if (now - entry.second > seconds_to_ns(cfg_.gamepad.stale_s) || !entry.first.connected())
      continue;
    if (cfg_.gamepad.pad_id >= 0 && id != static_cast<uint32_t>(cfg_.gamepad.pad_id)) continue;
    if (best == nullptr || entry.second > best_at) {
      best = &entry.first;
      best_at = entry.second;
    }
  }
  if (best == nullptr) {
    pad_.reset();
    return;
  }
  GamepadInput in;
  in.buttons = best->buttons();
  in.left_x = best->left_x();
  in.left_y = best->left_y();
  in.right_x = best->right_x();
  in.right_y = best->right_y();
  in.left_trigger = best->left_trigger();
  in.right_trigger = best->right_trigger();
  pad_ = in;
  pad_source_stamp_ = best->header().source_stamp_ns();
  const auto e = modes_->on_buttons(in.buttons, retargeter_->mapping().posture_buttons);
  if (e.mode_changed) enter_mode(modes_->mode(), now, "gamepad");
  if (!e.posture.empty()) start_posture(e.posture, now);
}

StepResult RetargeterNode::step(Context&) {
  driver_.run();
  return StepResult::running;
}

int64_t RetargeterNode::work(Context& ctx) {
  const int64_t now = mono_now_ns();
  read_state(now);
  msg::ModeRequest req;
  while (mode_in_->take_next(req)) {
    if (req.robot() != profile_->id() && !req.robot().empty()) continue;
    if (req.mode() > static_cast<uint8_t>(Mode::calibration)) {
      ++bad_input_;
      continue;
    }
    if (modes_->request(static_cast<Mode>(req.mode())).mode_changed)
      enter_mode(modes_->mode(), now,
                 "request: " + (req.reason().empty() ? std::string("-") : req.reason()));
  }
  read_gamepad(now);
  if (headset_in_) {
    if (auto h = headset_in_->take_latest()) {
      const auto& q = h->orientation();
      Eigen::Quaterniond hq(q.w(), q.x(), q.y(), q.z());
      if (hq.coeffs().allFinite() && std::abs(hq.norm() - 1.0) < 0.01) {
        headset_q_ = hq.normalized();
        headset_at_ = now;
      } else {
        ++bad_input_;
      }
    }
  }
  const Mode mode = modes_->mode();
  if (body_in_) {
    while (body_in_->take_next(body_msg_)) {
      decode(body_msg_, body_);
      if (mode == Mode::full_body) process_body(body_, body_msg_.header().source_stamp_ns(), now);
    }
  }
  if (skeleton_in_) {
    while (skeleton_in_->take_next(skeleton_msg_)) {
      decode(skeleton_msg_, body_, retargeter_->mapping().min_confidence);
      if (mode == Mode::full_body)
        process_body(body_, skeleton_msg_.header().source_stamp_ns(), now);
    }
  }
  // modes not driven by body samples publish at rate_hz
  if (now >= next_tick_) {
    next_tick_ = now + seconds_to_ns(1.0 / cfg_.rate_hz);
    if (mode == Mode::gamepad || (mode == Mode::full_body && cfg_.input == "none")) tick(now);
  }
  if (now >= next_report_) {
    next_report_ = now + kSecond / 2;
    report(ctx);
  }
  return std::min(next_tick_, next_report_);
}

void RetargeterNode::process_body(const BodyInput& in, int64_t source_stamp, int64_t now) {
  if (blend_armed_ ||
      (last_body_at_ != 0 && now - last_body_at_ > seconds_to_ns(cfg_.input_gap_s))) {
    blend_.start(blend_start(), now, cfg_.blend_time_s);
    blend_armed_ = false;
  }
  last_body_at_ = now;
  targets_.clear();
  retargeter_->map_body(in, targets_);
  if (headset_q_ && now - headset_at_ < seconds_to_ns(cfg_.headset.stale_s)) {
    if (!headset_ref_) headset_ref_ = *headset_q_;
    Eigen::Quaterniond q = *headset_q_;
    if (cfg_.headset.relative_yaw) {
      const Eigen::Vector3d f = headset_ref_->toRotationMatrix().col(0);
      q = Eigen::AngleAxisd(-std::atan2(f.y(), f.x()), Eigen::Vector3d::UnitZ()) * q;
    }
    retargeter_->map_headset(q, targets_);
  }
  if (pad_) {
    retargeter_->map_gamepad(*pad_, last_pad_map_ == 0 ? 0.0 : ns_to_seconds(now - last_pad_map_),
                             targets_);
    last_pad_map_ = now;
  }
  retargeter_->map_derived(targets_);
  blend_.apply(targets_.q, targets_.set, now);
  publish_joints(source_stamp, in.confidence, in.persons_in_view);
  // walking from the pelvis, within the area (seed 001 / seed 002)
  const auto& wp = retargeter_->mapping().walk;
  if (wp.from_body && in.has_orientations && in.segment_valid[kPelvis]) {
    const Eigen::Quaterniond& chest =
        in.segment_valid[kT8] ? in.orientation[kT8] : in.orientation[kPelvis];
    Walk w = walk_->update(source_stamp, in.position[kPelvis], chest);
    const double dt = last_walk_at_ == 0 ? 0.0 : std::min(0.1, ns_to_seconds(now - last_walk_at_));
    last_walk_at_ = now;
    w = walk_->limit_to_area(w, dt);
    if (blend_.active(now)) w = {};
    publish_walk(w, source_stamp);
  }
  if (retargeter_->mapping().hands.enabled) publish_hands(source_stamp);
  last_body_stamp_ = source_stamp;
}

void RetargeterNode::tick(int64_t now) {
  targets_.clear();
  if (posture_) {
    for (size_t i = 0; i < posture_->size(); ++i) {
      targets_.q[i] = (*posture_)[i];
      targets_.set[i] = 1;
    }
  }
  if (headset_q_ && now - headset_at_ < seconds_to_ns(cfg_.headset.stale_s))
    retargeter_->map_headset(*headset_q_, targets_);
  if (pad_ && modes_->mode() == Mode::full_body) {
    retargeter_->map_gamepad(*pad_, last_pad_map_ == 0 ? 0.0 : ns_to_seconds(now - last_pad_map_),
                             targets_);
    last_pad_map_ = now;
  }
  retargeter_->map_derived(targets_);
  blend_.apply(targets_.q, targets_.set, now);
  const int64_t stamp = pad_ ? pad_source_stamp_ : wall_now_ns();
  if (targets_.count() > 0) publish_joints(stamp, 1.0f, 1);
  if (modes_->mode() == Mode::gamepad) {
    Walk w;
    if (pad_ && !blend_.active(now))
      w = walk_from_sticks(retargeter_->mapping().walk, pad_->left_x, pad_->left_y, pad_->right_x);
    publish_walk(w, stamp);
  }
}

void RetargeterNode::publish_joints(int64_t source_stamp, float confidence, uint32_t persons) {
  const size_t n = targets_.count();
  if (n == 0) return;
  auto& names = target_msg_.names();
  auto& pos = target_msg_.positions();
  names.resize(n);
  pos.resize(n);
  target_msg_.velocities().clear();
  size_t k = 0;
  const auto& joints = profile_->joints();
  for (size_t i = 0; i < targets_.q.size(); ++i) {
    if (!targets_.set[i]) continue;
    if (names[k] != joints[i].name) names[k] = joints[i].name;
    pos[k] = targets_.q[i];
    last_out_[i] = targets_.q[i];
    ++k;
  }
  target_msg_.header().source_stamp_ns(source_stamp);
  target_msg_.tracking_confidence(confidence);
  target_msg_.persons_in_view(persons);
  target_msg_.mode(static_cast<uint8_t>(modes_->mode()));
  target_out_->write(target_msg_);
  ++published_;
}

void RetargeterNode::publish_walk(const Walk& w, int64_t source_stamp) {
  if (!walk_out_) return;
  walk_msg_.header().source_stamp_ns(source_stamp);
  walk_msg_.forward_mps(w.forward_mps);
  walk_msg_.side_mps(w.side_mps);
  walk_msg_.turn_radps(w.turn_radps);
  walk_out_->write(walk_msg_);
  ++walk_published_;
}

void RetargeterNode::publish_hands(int64_t source_stamp) {
  auto fill = [](msg::HandGoal& g, const std::optional<Eigen::Isometry3d>& t) {
    g.valid(t.has_value());
    if (!t) return;
    const Eigen::Quaterniond q(t->linear());
    g.pose().position().x(t->translation().x());
    g.pose().position().y(t->translation().y());
    g.pose().position().z(t->translation().z());
    g.pose().orientation().w(q.w());
    g.pose().orientation().x(q.x());
    g.pose().orientation().y(q.y());
    g.pose().orientation().z(q.z());
  };
  fill(hand_msg_.left(), retargeter_->hand_goal(Side::left));
  fill(hand_msg_.right(), retargeter_->hand_goal(Side::right));
  if (!hand_msg_.left().valid() && !hand_msg_.right().valid()) return;
  hand_msg_.header().source_stamp_ns(source_stamp);
  hand_out_->write(hand_msg_);
}

void RetargeterNode::report(Context& ctx) {
  const auto& s = retargeter_->stats();
  ctx.set_counter("targets_published", published_);
  ctx.set_counter("walk_published", walk_published_);
  ctx.set_counter("mode", static_cast<uint64_t>(modes_->mode()));
  ctx.set_counter("mode_changes", mode_changes_);
  ctx.set_counter("body_samples", s.body_samples);
  ctx.set_counter("skeleton_samples", s.skeleton_samples);
  ctx.set_counter("incomplete_inputs", s.incomplete_inputs);
  ctx.set_counter("ik_solves", s.ik_solves);
  ctx.set_counter("ik_failures", s.ik_failures);
  ctx.set_counter("bad_input", bad_input_);
  ctx.set_counter("joint_state_mismatch", state_mismatch_);
  if (body_in_) ctx.set_counter("body_pose_gaps", body_in_->gaps());
  if (skeleton_in_) ctx.set_counter("skeleton_gaps", skeleton_in_->gaps());
  ctx.set_counter("steps_dds", driver_.dds_steps());
  ctx.set_counter("steps_node", driver_.node_steps());
  const bool input_live = cfg_.input == "none" || (last_body_stamp_ != 0);
  if (modes_->mode() == Mode::full_body && !input_live)
    ctx.set_status(msg::STATUS_DEGRADED, "full-body mode: no operator/" + cfg_.input + " yet");
  else
    ctx.set_status(msg::STATUS_OK, "");
}

void RetargeterNode::deactivate(Context&) {}

}  // namespace mimic::retargeter
