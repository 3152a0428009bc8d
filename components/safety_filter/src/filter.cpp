#include "mimic/safety_filter/filter.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>

#include "mimic/core/clock.hpp"
#include "mimic/msg/buttons.hpp"

namespace mimic::safety_filter {
namespace {

constexpr int64_t kRecentNs = 500'000'000;  // LIMITED / REJECTED stay reported this long

bool finite(double x) { return std::isfinite(x); }

}  // namespace

Expected<std::unique_ptr<SafetyFilter>> SafetyFilter::create(
    const robot_model::RobotProfile& profile, const SafetyFilterConfig& cfg) {
  std::unique_ptr<SafetyFilter> f(new SafetyFilter());
  f->cfg_ = cfg;
  f->robot_ = profile.id();
  f->names_ = profile.joint_names();
  f->n_ = f->names_.size();
  const size_t n = f->n_;
  if (n == 0) return fail("robot profile " + profile.id() + " has no joints");

  for (const auto& j : profile.joints()) {
    JointLimits l;
    l.lower = j.lower_rad + cfg.limits.position_margin_rad;
    l.upper = j.upper_rad - cfg.limits.position_margin_rad;
    if (l.lower > l.upper) l.lower = l.upper = 0.5 * (j.lower_rad + j.upper_rad);
    l.v_max = j.velocity_radps * cfg.limits.velocity_scale;
    l.a_max = j.acceleration_radps2 * cfg.limits.acceleration_scale;
    f->limits_.push_back(l);
  }

  std::vector<double> jump_thr(n, cfg.jump.joint_threshold_rad);
  for (const auto& [joint, rad] : cfg.jump.joint_overrides) {
    const auto idx = profile.index(joint);
    if (!idx)
      return fail("jump.joint_overrides: '" + joint + "' is not a joint of " + profile.id());
    if (!(rad > 0) || !finite(rad))
      return fail("jump.joint_overrides." + joint + ": the threshold must be > 0");
    jump_thr[*idx] = rad;
  }

  auto posture = profile.posture(cfg.watchdog.safe_posture);
  if (!posture) return fail("watchdog.safe_posture: " + posture.error().message);
  f->safe_q_ = *posture;
  f->safe_name_ = cfg.watchdog.safe_posture.empty() ? profile.neutral() : cfg.watchdog.safe_posture;
  for (size_t i = 0; i < n; ++i)
    f->safe_q_[i] = std::clamp(f->safe_q_[i], f->limits_[i].lower, f->limits_[i].upper);

  if (cfg.watchdog.safe_after_s > 0 && cfg.watchdog.safe_after_s <= cfg.watchdog.hold_after_s) {
    return fail("watchdog.safe_after_s must be larger than watchdog.hold_after_s (or 0 = never)");
  }
  int bit = -1;
  if (!cfg.deadman.button.empty()) {
    const auto b = msg::button_bit(cfg.deadman.button);
    if (!b) return fail("deadman.button: unknown button '" + cfg.deadman.button + "'");
    bit = static_cast<int>(*b);
  }
  f->deadman_ = DeadmanTracker(bit, seconds_to_ns(cfg.deadman.timeout_s));
  // MODE_* (robot.idl)
  static const char* const kModes[] = {"idle", "gamepad", "full_body", "calibration"};
  for (const auto& m : cfg.deadman.modes) {
    const auto it = std::find(std::begin(kModes), std::end(kModes), m);
    if (it == std::end(kModes)) {
      return fail("deadman.modes: unknown mode '" + m +
                  "' (idle, gamepad, full_body, calibration)");
    }
    f->deadman_modes_ |= 1u << static_cast<unsigned>(it - std::begin(kModes));
  }

  f->check_ = TargetCheck(profile.id(), f->names_, cfg.gate);
  f->jump_ = JumpDetector(profile, cfg.jump, std::move(jump_thr));
  f->smoother_ = Smoother(cfg, f->limits_);
  f->period_s_ = 1.0 / cfg.command_rate_hz;
  f->walk_ = WalkLimiter(cfg.walk, f->period_s_);
  f->hold_ns_ = seconds_to_ns(cfg.watchdog.hold_after_s);
  f->safe_ns_ = seconds_to_ns(cfg.watchdog.safe_after_s);
  f->state_timeout_ns_ = seconds_to_ns(cfg.watchdog.joint_state_timeout_s);
  f->ramp_ns_ = cfg.ramp.enabled ? seconds_to_ns(cfg.ramp.ramp_time_s) : 0;
  f->startup_ns_ = seconds_to_ns(cfg.watchdog.startup_hold_s);

  f->restart_.assign(n, 0.0);
  f->goal_q_.assign(n, 0.0);
  f->q_meas_.assign(n, 0.0);
  f->v_meas_.assign(n, 0.0);
  f->ls_.assign(n, LimiterState{});
  f->cmd_.positions.assign(n, 0.0);
  f->cmd_.velocities.assign(n, 0.0);
  f->ramp_from_.assign(n, 0.0);
  return f;
}

void SafetyFilter::reject(Kind k, std::string why, int64_t now_ns) {
  count(k);
  last_reject_ns_ = now_ns;
  reject_reason_ = std::move(why);
}

Verdict SafetyFilter::on_target(const TargetView& t, int64_t now) {
  started(now);
  if (const Verdict v = check_.check(t, rejection_); v != Verdict::accepted) {
    reject(rejection_.kind, std::move(rejection_.why), now);
    return v;
  }
  target_mode_ = t.mode;
  if (const Verdict v = check_.gate(t, rejection_); v != Verdict::accepted) {
    gate_hold_ = true;
    gate_reason_ = rejection_.why;
    reject(rejection_.kind, std::move(rejection_.why), now);
    return v;
  }
  const std::vector<size_t>& idx = check_.indices();

  // A stream that was stale starts afresh: no jump reference, filters restart.
  if (last_ref_ns_ == 0 || now - last_ref_ns_ > hold_ns_) {
    // joints never targeted are taken where the robot is commanded now
    for (size_t i = 0; i < n_; ++i) restart_[i] = has_cmd_ ? ls_[i].q : q_meas_[i];
    jump_.restart(restart_);
  }
  if (last_target_ns_ == 0 || now - last_target_ns_ > hold_ns_) reset_pipeline();
  last_ref_ns_ = now;

  // Jumps (seed 003) are measured against the last ACCEPTED target: a spike and the return from it
  // cost one frame. A step that persists is held (not accepted after one frame): only once
  // jump.settle_frames more targets have stayed at the new level (each within the threshold of the
  // one before) is it accepted, through the activation ramp from the measured state.
  JumpResult jr = jump_.check(idx, t.positions);
  if (jr.verdict != Verdict::accepted) {
    if (!jr.settled) {
      reject(
          jr.verdict == Verdict::joint_jump ? Kind::jump_rejected : Kind::cartesian_jump_rejected,
          std::move(jr.why), now);
      return jr.verdict;
    }
    // the new level lasted: accept it, afresh (filters restarted), through the activation ramp
    count(Kind::step_reengaged);
    reset_pipeline();
    if (mode_ == Mode::following) start_ramp(now);
  }
  jump_.accept(idx, t.positions);

  // accepted: moving average -> Kalman filter
  gate_hold_ = false;
  last_target_ns_ = now;
  newest_source_stamp_ = t.source_stamp_ns;
  bool bounded = false;
  for (size_t k = 0; k < idx.size(); ++k) {
    bool fault = false;
    if (smoother_.update(idx[k], t.positions[k], t.source_stamp_ns, now, fault)) bounded = true;
    if (fault) count(Kind::fault);
  }
  if (bounded) {
    count(Kind::kalman_bounded);
    last_limit_ns_ = now;
    limit_note_ = LimitNote::kalman_bounded;
  }
  return Verdict::accepted;
}

bool SafetyFilter::on_joint_state(const JointStateView& s, int64_t now) {
  started(now);
  auto bad = [&](const std::string& why) {
    count(Kind::joint_state_rejected);
    last_reject_ns_ = now;
    reject_reason_ = why;
    return false;
  };
  if (s.robot != robot_)
    return bad(fmt::format("joint_state for robot '{}', this filter drives '{}'", s.robot, robot_));
  if (s.positions.size() != s.names.size() || s.names.size() < n_) {
    return bad(fmt::format("joint_state with {} names and {} positions for {} joints",
                           s.names.size(), s.positions.size(), n_));
  }
  // The robot may report more joints than the profile controls: map the profile's joints.
  if (s.names != state_names_) {
    std::vector<size_t> idx(n_);
    for (size_t i = 0; i < n_; ++i) {
      auto it = std::find(s.names.begin(), s.names.end(), names_[i]);
      if (it == s.names.end()) return bad("joint_state lacks joint " + names_[i]);
      idx[i] = static_cast<size_t>(it - s.names.begin());
    }
    state_names_ = s.names;
    state_idx_ = std::move(idx);
  }
  const bool has_v = s.velocities.size() == s.names.size();
  for (size_t i = 0; i < n_; ++i) {
    const double q = s.positions[state_idx_[i]];
    if (!finite(q)) return bad("joint_state with a non-finite position for " + names_[i]);
  }
  for (size_t i = 0; i < n_; ++i) {
    q_meas_[i] = s.positions[state_idx_[i]];
    const double v = has_v ? s.velocities[state_idx_[i]] : 0.0;
    v_meas_[i] = finite(v) ? v : 0.0;
  }
  last_state_ns_ = now;
  if (!has_state_) {
    has_state_ = true;
    for (size_t i = 0; i < n_; ++i) {
      const double q = std::clamp(q_meas_[i], limits_[i].lower, limits_[i].upper);
      ls_[i] = LimiterState{q, 0.0};
      goal_q_[i] = q;
      jump_.place_untargeted(i, q);  // joints no target has named yet are where the robot is
    }
  }
  return true;
}

EStopLatch::Change SafetyFilter::on_estop(const EStopEvent& e, int64_t now) {
  started(now);
  const auto c = latch_.on_event(e);
  if (c == EStopLatch::Change::engaged) count(Kind::estop);
  if (c == EStopLatch::Change::reset) reset_by_ = std::string(e.source);
  if (c == EStopLatch::Change::enabled) reset_by_.clear();
  return c;
}

void SafetyFilter::on_gamepad(uint32_t pad_id, bool connected, uint32_t buttons, int64_t now) {
  deadman_.on_gamepad(pad_id, connected, buttons, now);
}

Mode SafetyFilter::evaluate_mode(int64_t now) const {
  ModeInputs in;
  in.has_robot_state = has_state_;
  in.estop_latched = latch_.latched();
  in.enabled = latch_.enabled();
  in.deadman_released = deadman_applies() && !deadman_.held(now);
  in.robot_state_stale = now - last_state_ns_ > state_timeout_ns_;
  in.starting = now - start_ns_ < startup_ns_;
  in.has_target = last_target_ns_ != 0;
  in.tracking_hold = gate_hold_ || jump_.holding();
  in.target_age_ns = now - last_target_ns_;
  in.hold_after_ns = hold_ns_;
  in.safe_after_ns = safe_ns_;
  return safety_filter::evaluate_mode(in);
}

void SafetyFilter::set_mode(Mode m, int64_t now) {
  if (m == mode_) return;
  if (m == Mode::following) {
    // Joints not targeted since the stream (re)started keep their last command.
    for (size_t i = 0; i < n_; ++i) {
      if (!smoother_.targeted(i)) goal_q_[i] = ls_[i].q;
    }
    start_ramp(now);
  }
  // A hold for untrustworthy tracking is counted as gate_rejected already.
  const auto& entry = mode_row(m).on_entry;
  if (entry && !(m == Mode::holding && gate_hold_)) count(*entry);
  if (m != Mode::following) ramp_active_ = false;
  mode_ = m;
  mode_since_ns_ = now;
}

void SafetyFilter::start_ramp(int64_t now) {
  if (ramp_ns_ <= 0) return;
  ramp_active_ = true;
  ramp_t0_ns_ = now;
  for (size_t i = 0; i < n_; ++i)
    ramp_from_[i] = std::clamp(q_meas_[i], limits_[i].lower, limits_[i].upper);
}

bool SafetyFilter::ramping(int64_t now) const {
  return ramp_active_ && now - ramp_t0_ns_ < ramp_ns_;
}

const Command* SafetyFilter::command(int64_t now) {
  started(now);
  set_mode(evaluate_mode(now), now);
  if (mode_ == Mode::waiting_robot) {
    code_ = compute_code(now);
    return nullptr;
  }
  double dt = period_s_;
  if (has_cmd_) {
    if (now <= last_cmd_ns_) {  // no time has passed: the same positions (nothing can move in 0 s)
      cmd_.source_stamp_ns = newest_source_stamp_;
      code_ = compute_code(now);
      return &cmd_;
    }
    // the real elapsed time (the commands' stamps are their steps' times, so a late step may move
    // further, the finite differences stay within the limits), up to 3 periods: a stall longer
    // than that shows as a slow-down, not a lurch
    dt = std::min(ns_to_seconds(now - last_cmd_ns_), 3 * period_s_);
  }

  if (mode_ == Mode::estop) {
    // E-stop wins over everything: hold the measured position, zero velocity.
    for (size_t i = 0; i < n_; ++i) {
      const double q = std::clamp(q_meas_[i], limits_[i].lower, limits_[i].upper);
      ls_[i] = LimiterState{q, 0.0};
      cmd_.positions[i] = q;
      cmd_.velocities[i] = 0.0;
    }
  } else {
    LimiterInput in;
    in.dt = dt;
    in.period = period_s_;
    in.meas_age = ns_to_seconds(now - last_state_ns_);
    in.loop_delay = cfg_.limits.loop_delay_s;
    const bool following = mode_ == Mode::following;
    const bool ramp = following && ramping(now);
    if (following && !ramp) ramp_active_ = false;
    double s = 1, ds = 0;
    if (ramp) {
      const double u = std::clamp(
          static_cast<double>(now - ramp_t0_ns_) / static_cast<double>(ramp_ns_), 0.0, 1.0);
      s = u * u * (3 - 2 * u);
      ds = 6 * u * (1 - u) / ns_to_seconds(ramp_ns_);
    }
    uint8_t flags_all = 0;
    size_t first_limited = n_;
    bool clipped_goal = false;  // a target beyond the position limits
    for (size_t i = 0; i < n_; ++i) {
      double p, v;
      in.speed_scale = 1.0;
      if (following) {
        if (smoother_.targeted(i)) {
          smoother_.goal(i, now, p, v);
          if (p < limits_[i].lower || p > limits_[i].upper) {
            clipped_goal = true;
            if (first_limited == n_) first_limited = i;
            p = std::clamp(p, limits_[i].lower, limits_[i].upper);
          }
          v = std::clamp(v, -limits_[i].v_max, limits_[i].v_max);
        } else {
          p = goal_q_[i];
          v = 0;
        }
        if (ramp) {
          const double from = ramp_from_[i];
          v = s * v + ds * (p - from);
          p = from + s * (p - from);
        }
      } else if (mode_ == Mode::safe_posture) {
        p = safe_q_[i];
        v = 0;
        in.speed_scale = cfg_.watchdog.safe_velocity_scale;
      } else {
        p = ls_[i].q;  // holding: stop as fast as the acceleration limit allows
        v = 0;
      }
      in.goal_lo = -1e300;
      in.goal_hi = 1e300;
      if (following && smoother_.targeted(i) &&
          smoother_.goal_range(i, now, in.goal_lo, in.goal_hi)) {
        in.goal_tol = cfg_.limits.goal_overshoot_rad;
        if (ramp) {  // the blend starts at the measured state: its path is in the range too
          in.goal_lo = std::min(in.goal_lo, ramp_from_[i]);
          in.goal_hi = std::max(in.goal_hi, ramp_from_[i]);
        }
      } else {
        in.goal_lo = -1e300;
        in.goal_hi = 1e300;
      }
      in.p_des = p;
      in.v_des = v;
      in.q_meas = q_meas_[i];
      in.v_meas = v_meas_[i];
      const uint8_t f = limit_step(limits_[i], in, ls_[i]);
      if (following && !ramp && f != 0) {
        if (first_limited == n_) first_limited = i;
        flags_all |= f;
      }
      if (f & kLimitOverride) flags_all |= kLimitOverride;
      if (f & kLimitGoal) flags_all |= kLimitGoal;
      cmd_.positions[i] = ls_[i].q;
      cmd_.velocities[i] = ls_[i].v;
    }
    if (clipped_goal && !ramp) flags_all |= kLimitPosition;
    if (flags_all & kLimitPosition) count(Kind::clip_position);
    if (flags_all & kLimitVelocity) count(Kind::clip_velocity);
    if (flags_all & kLimitAcceleration) count(Kind::clip_acceleration);
    if (flags_all & kLimitOverride) count(Kind::limit_override);
    if (flags_all & kLimitGoal) count(Kind::goal_braked);
    if ((flags_all & (kLimitPosition | kLimitVelocity | kLimitAcceleration | kLimitGoal)) != 0 &&
        first_limited < n_) {
      last_limit_ns_ = now;
      limit_joint_ = first_limited;
      limit_note_ = (flags_all & kLimitPosition)       ? LimitNote::position
                    : (flags_all & kLimitVelocity)     ? LimitNote::velocity
                    : (flags_all & kLimitAcceleration) ? LimitNote::acceleration
                                                       : LimitNote::braked;
    }
  }
  // Never publish a non-finite value (cannot happen; a fault if it does): hold the measured state.
  bool ok = true;
  for (size_t i = 0; i < n_; ++i)
    ok = ok && finite(cmd_.positions[i]) && finite(cmd_.velocities[i]);
  if (!ok) {
    count(Kind::fault);
    for (size_t i = 0; i < n_; ++i) {
      const double q =
          std::clamp(finite(q_meas_[i]) ? q_meas_[i] : 0.5 * (limits_[i].lower + limits_[i].upper),
                     limits_[i].lower, limits_[i].upper);
      ls_[i] = LimiterState{q, 0.0};
      cmd_.positions[i] = q;
      cmd_.velocities[i] = 0.0;
    }
  }
  cmd_.source_stamp_ns = newest_source_stamp_;
  has_cmd_ = true;
  last_cmd_ns_ = now;
  code_ = ok ? compute_code(now) : static_cast<uint8_t>(kFault);
  return &cmd_;
}

// What a code needs: the recent interventions while following (every command asks, so nothing
// more).
ModeContext SafetyFilter::recent_context(int64_t now) const {
  ModeContext c;
  c.recent_reject = last_reject_ns_ != 0 && now - last_reject_ns_ < kRecentNs;
  c.ramping = ramping(now);
  c.recent_limit = last_limit_ns_ != 0 && now - last_limit_ns_ < kRecentNs;
  return c;
}

// What a reason needs besides: the figures it is written with.
ModeContext SafetyFilter::mode_context(int64_t now) const {
  ModeContext c = recent_context(now);
  c.target_age_s = last_target_ns_ == 0 ? 0.0 : ns_to_seconds(now - last_target_ns_);
  c.state_age_s = ns_to_seconds(now - last_state_ns_);
  c.estop_source = latch_.source();
  c.estop_reason = latch_.reason();
  c.reset_by = reset_by_;
  c.deadman_button = cfg_.deadman.button;
  c.live_pads = deadman_.live_pads(now);
  c.safe_posture = safe_name_;
  c.starting = now - start_ns_ < startup_ns_;
  c.gate_hold = gate_hold_;
  c.gate_reason = gate_reason_;
  c.step_hold = jump_.holding();
  c.reject_reason = reject_reason_;
  c.ramp_elapsed_s = ns_to_seconds(now - ramp_t0_ns_);
  c.ramp_time_s = ns_to_seconds(ramp_ns_);
  switch (limit_note_) {
    case LimitNote::none: limit_reason_.clear(); break;
    case LimitNote::kalman_bounded:
      limit_reason_ = "Kalman estimate projected onto the joint bounds";
      break;
    default: {
      const char* what = limit_note_ == LimitNote::position       ? "position limited"
                         : limit_note_ == LimitNote::velocity     ? "velocity limited"
                         : limit_note_ == LimitNote::acceleration ? "acceleration limited"
                                                                  : "braked not to overshoot the "
                                                                    "recent targets";
      limit_reason_ = fmt::format("{} {}", names_[limit_joint_], what);
    }
  }
  c.limit_reason = limit_reason_;
  return c;
}

uint8_t SafetyFilter::compute_code(int64_t now) const {
  return mode_code(mode_, recent_context(now));
}

std::string SafetyFilter::reason(int64_t now) const {
  return mode_reason(mode_, mode_context(now));
}

uint64_t SafetyFilter::interventions() const {
  uint64_t s = 0;
  for (auto c : counters_) s += c;
  return s;
}

bool SafetyFilter::on_walk_target(std::string_view robot, double forward_mps, double side_mps,
                                  double turn_radps, int64_t source_stamp_ns, int64_t now) {
  if (robot != robot_ || !finite(forward_mps) || !finite(side_mps) || !finite(turn_radps)) {
    reject(Kind::walk_rejected,
           robot != robot_ ? fmt::format("walk_target for robot '{}'", robot)
                           : std::string("walk_target with a non-finite value"),
           now);
    return false;
  }
  if (walk_.set_target(forward_mps, side_mps, turn_radps, source_stamp_ns, now))
    count(Kind::walk_clipped);
  return true;
}

// Zeroed on e-stop, deadman, a robot state that stopped or untrustworthy tracking (and by the
// limiter for a stale walk stream). Stale joint targets alone do not stop walking: the gamepad
// mode walks without them.
bool SafetyFilter::walk_allowed(int64_t now) const {
  return !latch_.latched() && latch_.enabled() && !(deadman_applies() && !deadman_.held(now)) &&
         now - last_state_ns_ <= state_timeout_ns_ && !gate_hold_;
}

std::optional<WalkOutput> SafetyFilter::walk(int64_t now) {
  if (!has_state_) return std::nullopt;
  return walk_.step(walk_allowed(now), now);
}

}  // namespace mimic::safety_filter
