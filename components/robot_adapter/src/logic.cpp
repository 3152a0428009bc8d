#include "mimic/robot_adapter/logic.hpp"
#include "mimic/core/clock.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>

#include "mimic/core/log.hpp"
#include "mimic/robot_model/motion_limits.hpp"

namespace mimic::robot_adapter {
namespace {}  // namespace

AdapterLogic::AdapterLogic(const robot_model::RobotProfile& profile, LogicOptions options)
    : profile_(profile), opt_(options), n_(profile.joints().size()) {
  for (const auto& j : profile.joints()) {
    vmax_.push_back(j.velocity_radps * opt_.velocity_scale);
    amax_.push_back(j.acceleration_radps2 * opt_.acceleration_scale);
  }
  vel_.assign(n_, 0.0);
  goal_vel_.assign(n_, 0.0);
  cmd_.positions.assign(n_, 0.0);
  goal_.assign(n_, 0.0);
  posture_speed_.assign(n_, 0.0);
}

void AdapterLogic::reset(const std::vector<double>& q, int64_t now_ns, int64_t start_wall_ns) {
  accept_after_ns_ = now_ns + seconds_to_ns(opt_.startup_hold_s);
  latch_.set_start_wall(start_wall_ns);  // a latch restored at start stays
  for (size_t i = 0; i < n_; ++i) cmd_.positions[i] = profile_.joints()[i].clamp(q[i]);
  goal_ = cmd_.positions;
  vel_.assign(n_, 0.0);
  goal_vel_.assign(n_, 0.0);
  goal_kind_ = Goal::neutral;
  cmd_.base = {};
  walk_ = {};
  have_source_ = lost_ = false;
  applied_stamp_ns_ = 0;
}

void AdapterLogic::restore_estop(bool latched, std::string source, std::string reason) {
  latch_.restore(latched, std::move(source), std::move(reason));
  if (latched) goal_kind_ = Goal::estop;
}

std::string AdapterLogic::estop_reason() const {
  if (!latch_.latched()) return "";
  return "e-stop latched by '" + latch_.source() + "'" +
         (latch_.reason().empty() ? "" : ": " + latch_.reason());
}

bool AdapterLogic::map_names(const std::vector<std::string>& names) {
  if (cached_ok_ && names == cached_names_) return true;
  cached_ok_ = false;
  if (names.size() != n_) return false;
  std::vector<size_t> map(n_);
  std::vector<bool> used(n_, false);
  for (size_t i = 0; i < n_; ++i) {
    const auto idx = profile_.index(names[i]);
    if (!idx || used[*idx]) return false;
    used[*idx] = true;
    map[i] = *idx;
  }
  cached_names_ = names;
  cached_map_ = std::move(map);
  cached_ok_ = true;
  return true;
}

bool AdapterLogic::source_active(int64_t now_ns) const {
  return have_source_ && now_ns - last_valid_ns_ <= seconds_to_ns(opt_.command_timeout_s);
}

void AdapterLogic::on_joint_command(const msg::JointCommand& m, int64_t now_ns,
                                    int64_t wall_now_ns) {
  ++c_.commands;
  auto reject = [&](uint64_t& counter, std::string why) {
    ++counter;
    last_rejection_ = std::move(why);
    static RateLimit rl(1.0);
    if (rl.ready()) log().warn("joint_command ignored: {}", last_rejection_);
  };
  if (m.robot() != profile_.id()) {
    return reject(c_.rejected_robot,
                  "robot '" + m.robot() + "', this adapter drives '" + profile_.id() + "'");
  }
  if (!map_names(m.names())) {
    return reject(c_.rejected_names, std::to_string(m.names().size()) +
                                         " joint names that are not the " + std::to_string(n_) +
                                         " joints of " + profile_.id());
  }
  if (m.positions().size() != n_ || (!m.velocities().empty() && m.velocities().size() != n_)) {
    return reject(c_.rejected_size, "positions/velocities of the wrong length");
  }
  for (double q : m.positions()) {
    if (!std::isfinite(q)) return reject(c_.rejected_nonfinite, "non-finite position");
  }
  for (double v : m.velocities()) {
    if (!std::isfinite(v)) return reject(c_.rejected_nonfinite, "non-finite velocity");
  }
  if (opt_.max_command_age_s > 0) {
    const int64_t stamp = m.header().publish_stamp_ns();
    const double age_s = ns_to_seconds(wall_now_ns - stamp);
    if (stamp == 0)
      return reject(c_.rejected_late, "no publish stamp: the command's age is unknown");
    if (!(std::fabs(age_s) <= opt_.max_command_age_s)) {
      return reject(c_.rejected_late,
                    fmt::format("{} ms {} (max_command_age_s {:g}; are the clocks synchronised?)",
                                std::lround(std::fabs(age_s) * 1e3),
                                age_s >= 0 ? "old" : "in the future", opt_.max_command_age_s));
    }
  }
  if (now_ns < accept_after_ns_) {
    ++c_.ignored_startup;
    return;
  }
  // a valid command: the source is alive
  have_source_ = true;
  last_valid_ns_ = now_ns;
  if (latch_.latched()) {
    ++c_.ignored_estop;
    return;
  }
  if (!latch_.enabled()) {
    ++c_.ignored_disabled;
    return;
  }
  bool clipped = false;
  for (size_t i = 0; i < n_; ++i) {
    const size_t k = cached_map_[i];
    const double q = m.positions()[i];
    const double qc = profile_.joints()[k].clamp(q);
    clipped = clipped || qc != q;
    goal_[k] = qc;
    goal_vel_[k] = m.velocities().empty() ? 0.0 : m.velocities()[i];
  }
  if (clipped) ++c_.position_clips;
  if (lost_) log().info("command source back: following joint_command again");
  lost_ = false;
  goal_kind_ = Goal::command;
  applied_stamp_ns_ = m.header().source_stamp_ns();
  ++c_.applied;
}

void AdapterLogic::on_walk_command(const msg::WalkCommand& w, int64_t now_ns) {
  ++c_.walk_commands;
  if (w.robot() != profile_.id() || !std::isfinite(w.forward_mps()) ||
      !std::isfinite(w.side_mps()) || !std::isfinite(w.turn_radps())) {
    ++c_.walk_rejected;
    static RateLimit rl(1.0);
    if (rl.ready())
      log().warn("walk_command ignored (robot '{}' or non-finite velocity)", w.robot());
    return;
  }
  if (latch_.latched() || !latch_.enabled()) return;
  BaseVelocity v{std::clamp(w.forward_mps(), -opt_.max_forward_mps, opt_.max_forward_mps),
                 std::clamp(w.side_mps(), -opt_.max_side_mps, opt_.max_side_mps),
                 std::clamp(w.turn_radps(), -opt_.max_turn_radps, opt_.max_turn_radps)};
  if (v.forward_mps != w.forward_mps() || v.side_mps != w.side_mps() ||
      v.turn_radps != w.turn_radps()) {
    ++c_.walk_clips;
  }
  walk_ = v;
  last_walk_ns_ = now_ns;
}

void AdapterLogic::on_posture_request(const msg::PostureRequest& p, int64_t now_ns) {
  if (p.robot() != profile_.id()) {
    ++c_.postures_rejected;
    log().warn("posture_request for robot '{}' ignored (this is {})", p.robot(), profile_.id());
    return;
  }
  auto q = profile_.posture(p.posture());
  if (!q) {
    ++c_.postures_rejected;
    log().warn("posture_request ignored: {}", q.error().message);
    return;
  }
  if (latch_.latched() || !latch_.enabled() || source_active(now_ns)) {
    ++c_.postures_refused;
    log().warn("posture '{}' refused: {}", p.posture(),
               latch_.latched()    ? "e-stop latched"
               : !latch_.enabled() ? "not enabled"
                                   : "a command source is active");
    return;
  }
  const double blend =
      std::isfinite(p.blend_time_s()) && p.blend_time_s() > 0 ? p.blend_time_s() : 0.0;
  for (size_t i = 0; i < n_; ++i) {
    const double dist = std::abs((*q)[i] - cmd_.positions[i]);
    posture_speed_[i] = blend > 0 ? std::min(vmax_[i], std::max(dist / blend, 1e-3)) : vmax_[i];
  }
  goal_ = *q;
  goal_kind_ = Goal::posture;
  posture_name_ = p.posture().empty() ? profile_.neutral() : p.posture();
  ++c_.postures;
  log().info("moving to posture '{}'", posture_name_);
}

EStopLatch::Change AdapterLogic::on_estop(const msg::EStop& e,
                                          const std::vector<double>& q_measured) {
  using C = EStopLatch::Change;
  const C c = latch_.on_event(
      {e.engage(), e.reset(), e.enable(), e.source(), e.reason(), e.header().publish_stamp_ns()});
  if (e.engage()) {
    ++c_.estops;
    log().warn("E-STOP engage from '{}': {}", e.source(), e.reason());
    for (size_t i = 0; i < n_; ++i) goal_[i] = profile_.joints()[i].clamp(q_measured[i]);
    cmd_.positions = goal_;  // hold where the robot is, now
    vel_.assign(n_, 0.0);
    hold_pending_ = true;
    goal_kind_ = Goal::estop;
    walk_ = {};
  }
  switch (c) {
    case C::reset:
      ++c_.estop_resets;
      log().warn("e-stop reset by '{}': holding until an operator's enable", e.source());
      if (goal_kind_ == Goal::estop) goal_kind_ = Goal::hold;
      break;
    case C::enabled: log().warn("enabled by '{}': joint commands are followed", e.source()); break;
    case C::enable_refused:
      log().warn("enable from '{}' refused: the e-stop is latched; reset it first", e.source());
      break;
    case C::history_ignored:
      log().info("{} from '{}' ignored: published before this process started",
                 e.reset() ? "reset" : "enable", e.source());
      break;
    default: break;
  }
  return c;
}

void AdapterLogic::hold_position(const std::vector<double>& q_measured) {
  if (q_measured.size() != n_) return;
  for (size_t i = 0; i < n_; ++i) goal_[i] = profile_.joints()[i].clamp(q_measured[i]);
  cmd_.positions = goal_;
  vel_.assign(n_, 0.0);
  goal_vel_.assign(n_, 0.0);
  hold_pending_ = true;
  if (goal_kind_ != Goal::estop) goal_kind_ = Goal::hold;
  walk_ = {};
  ++c_.robot_holds;
}

const BackendCommand& AdapterLogic::tick(int64_t now_ns, double dt,
                                         const std::vector<double>& q_measured) {
  if (have_source_ && !lost_ && !source_active(now_ns)) {
    lost_ = true;
    ++c_.source_lost;
    log().warn("command source lost: no valid joint_command for {} s, holding position",
               opt_.command_timeout_s);
    if (goal_kind_ == Goal::command) {
      // hold where the setpoint stops when it brakes now (at a_max: no overshoot and return)
      for (size_t i = 0; i < n_; ++i) {
        goal_[i] = profile_.joints()[i].clamp(cmd_.positions[i] +
                                              robot_model::stopping_offset(vel_[i], amax_[i]));
      }
      goal_kind_ = Goal::hold;
    }
  }
  // base
  if (latch_.latched() || !latch_.enabled()) {
    walk_ = {};
  } else if (!walk_.zero() && now_ns - last_walk_ns_ > seconds_to_ns(opt_.walk_timeout_s)) {
    walk_ = {};
    ++c_.walk_timeouts;
  }
  cmd_.base = walk_;
  // joints: toward the goal within the velocity and acceleration limits, stopping at the goal and
  // inside the position limits, never running further ahead of the robot than the window
  const bool measured = q_measured.size() == n_;
  bool vclip = false, aclip = false, tclip = false;
  if (dt > 0) {
    for (size_t i = 0; i < n_; ++i) {
      const auto& j = profile_.joints()[i];
      const double vcap = goal_kind_ == Goal::posture ? posture_speed_[i] : vmax_[i];
      const double a = amax_[i];
      const double q = cmd_.positions[i];
      double& v = vel_[i];
      const double v_goal =
          goal_kind_ == Goal::command ? std::clamp(goal_vel_[i], -vcap, vcap) : 0.0;
      const double wanted = robot_model::approach_velocity(q, goal_[i], v_goal, a, dt);
      double vn = std::clamp(wanted, -vcap, vcap);
      vclip = vclip || vn != wanted;
      // the acceleration between this step and the last is (v_new - v) / ((dt_prev + dt) / 2), as
      // finite differences over non-uniform intervals see it (cycles are not exactly periodic)
      const double dv = a * 0.5 * (dt_prev_ + dt);
      const double va = std::clamp(vn, v - dv, v + dv);
      aclip = aclip || va != vn;
      vn = va;
      if (measured && std::isfinite(q_measured[i])) {
        const double ahead = q - q_measured[i];
        if (ahead > opt_.tracking_window_rad && vn > 0) {
          vn = std::min(vn, std::max(0.0, v - dv));
          tclip = true;
        } else if (ahead < -opt_.tracking_window_rad && vn < 0) {
          vn = std::max(vn, std::min(0.0, v + dv));
          tclip = true;
        }
      }
      vn = std::clamp(vn, -robot_model::braking_speed(q - j.lower_rad, a, dt),
                      robot_model::braking_speed(j.upper_rad - q, a, dt));
      const double qn = j.clamp(q + vn * dt);
      v = (qn - q) / dt;
      cmd_.positions[i] = qn;
    }
  }
  if (dt > 0) dt_prev_ = dt;
  if (goal_kind_ == Goal::command) {
    if (vclip) ++c_.velocity_clips;
    if (aclip) ++c_.acceleration_clips;
  }
  if (tclip) ++c_.tracking_clips;
  cmd_.hold = hold_pending_;
  hold_pending_ = false;
  return cmd_;
}

}  // namespace mimic::robot_adapter
