#include "node.hpp"

#include <thread>

#include "mimic/core/clock.hpp"
#include "mimic/robot_model/profile.hpp"

namespace mimic::sim_operator {

void SimOperatorNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  auto p = robot_model::RobotProfile::load_by_id(cfg.robot);
  if (!p) throw config::ConfigError("robot: " + p.error().message);
  names_ = p->joint_names();
  model_.emplace(cfg.human, names_);
  state_in_ =
      ctx.participant().reader<msg::JointState>("robot/joint_state", dds::Qos::sensor_stream());
  out_ = ctx.participant().writer<msg::BodyPose>("operator/body_pose", dds::Qos::sensor_stream());
  msg_.segments().resize(23);
  for (uint32_t i = 0; i < 23; ++i) msg_.segments()[i].id(i + 1);
}

StepResult SimOperatorNode::step(Context& ctx) {
  const bool due = tick_.wait(20'000'000);  // the robot's state is observed meanwhile
  msg::JointState s;
  while (state_in_->take_next(s)) {
    // a malformed state (another robot, other joints, fewer positions than names) is not observed
    if (s.robot() != cfg_.robot || s.names().size() != names_.size() ||
        s.positions().size() != names_.size())
      continue;
    std::vector<double> q(names_.size());
    bool ok = true;
    for (size_t k = 0; k < names_.size(); ++k) {
      ok &= s.names()[k] == names_[k];
      q[k] = s.positions()[k];
    }
    if (!ok) continue;
    model_->observe(ns_to_seconds(mono_now_ns()), q);
    ++observed_;
  }
  if (!due) return StepResult::running;
  const int64_t t = mono_now_ns();
  if (cfg_.repetition_period_s > 0 && t >= next_rep_) {
    model_->new_repetition();
    next_rep_ = t + seconds_to_ns(cfg_.repetition_period_s);
  }
  std::array<SegmentOut, 23> segs;
  if (model_->pose(ns_to_seconds(t), segs)) {
    for (size_t i = 0; i < 23; ++i) {
      auto& m = msg_.segments()[i];
      m.position().x(segs[i].position.x());
      m.position().y(segs[i].position.y());
      m.position().z(segs[i].position.z());
      m.orientation().w(segs[i].orientation.w());
      m.orientation().x(segs[i].orientation.x());
      m.orientation().y(segs[i].orientation.y());
      m.orientation().z(segs[i].orientation.z());
    }
    msg_.sample_counter(static_cast<uint32_t>(published_));
    msg_.header().source_stamp_ns(wall_now_ns());
    out_->write(msg_);
    ++published_;
  }
  ctx.set_counter("body_published", published_);
  ctx.set_counter("joint_states_observed", observed_);
  ctx.set_counter("loop_overruns", tick_.overruns());
  ctx.set_status(observed_ > 0 ? msg::STATUS_OK : msg::STATUS_DEGRADED,
                 observed_ > 0 ? "" : "no robot/joint_state yet");
  return StepResult::running;
}

}  // namespace mimic::sim_operator
