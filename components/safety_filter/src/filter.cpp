#include "mimic/safety_filter/filter.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>

#include "mimic/msg/buttons.hpp"

namespace mimic::safety_filter {
namespace {

constexpr int64_t kRecentNs = 500'000'000;  // LIMITED / REJECTED stay reported this long

constexpr double kAbsurd =
    1000.0;  // |value| beyond this is garbage, not a joint angle (rad, m, rad/s)

int64_t ns(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }
bool finite(double x) { return std::isfinite(x); }

}  // namespace

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::nan_rejected: return "nan_rejected";
    case Kind::robot_rejected: return "robot_rejected";
    case Kind::name_rejected: return "name_rejected";
    case Kind::malformed_rejected: return "malformed_rejected";
    case Kind::gate_rejected: return "gate_rejected";
    case Kind::jump_rejected: return "jump_rejected";
    case Kind::cartesian_jump_rejected: return "cartesian_jump_rejected";
    case Kind::kalman_bounded: return "kalman_bounded";
    case Kind::clip_position: return "clip_position";
    case Kind::clip_velocity: return "clip_velocity";
    case Kind::clip_acceleration: return "clip_acceleration";
    case Kind::limit_override: return "limit_override";
    case Kind::step_reengaged: return "step_reengaged";
    case Kind::goal_braked: return "goal_braked";
    case Kind::stale_hold: return "stale_hold";
    case Kind::safe_posture: return "safe_posture";
    case Kind::deadman: return "deadman";
    case Kind::estop: return "estop";
    case Kind::joint_state_stale: return "joint_state_stale";
    case Kind::joint_state_rejected: return "joint_state_rejected";
    case Kind::walk_rejected: return "walk_rejected";
    case Kind::walk_clipped: return "walk_clipped";
    case Kind::fault: return "fault";
    case Kind::count: break;
  }
  return "?";
}

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::waiting_robot: return "waiting_robot";
    case Mode::disabled: return "disabled";
    case Mode::waiting_target: return "waiting_target";
    case Mode::following: return "following";
    case Mode::holding: return "holding";
    case Mode::safe_posture: return "safe_posture";
    case Mode::deadman: return "deadman";
    case Mode::estop: return "estop";
    case Mode::robot_stale: return "robot_stale";
  }
  return "?";
}

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::accepted: return "accepted";
    case Verdict::wrong_robot: return "wrong_robot";
    case Verdict::malformed: return "malformed";
    case Verdict::unknown_joint: return "unknown_joint";
    case Verdict::non_finite: return "non_finite";
    case Verdict::gate: return "gate";
    case Verdict::joint_jump: return "joint_jump";
    case Verdict::cartesian_jump: return "cartesian_jump";
  }
  return "?";
}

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

  f->jump_thr_.assign(n, cfg.jump.joint_threshold_rad);
  for (const auto& o : cfg.jump.joint_overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos)
      return fail("jump.joint_overrides: '" + o + "' is not JointName=rad");
    const std::string jn = o.substr(0, eq);
    const auto idx = profile.index(jn);
    if (!idx) return fail("jump.joint_overrides: '" + jn + "' is not a joint of " + profile.id());
    double v = 0;
    try {
      size_t used = 0;
      v = std::stod(o.substr(eq + 1), &used);
      if (used != o.size() - eq - 1) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      return fail("jump.joint_overrides: '" + o + "': cannot read the threshold");
    }
    if (!(v > 0) || !finite(v))
      return fail("jump.joint_overrides: '" + o + "': the threshold must be > 0");
    f->jump_thr_[*idx] = v;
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
  f->deadman_ = DeadmanTracker(bit, ns(cfg.deadman.timeout_s));
  static const char* const kModes[] = {"idle", "gamepad", "full_body",
                                       "calibration"};  // MODE_* (robot.idl)
  for (const auto& m : cfg.deadman.modes) {
    const auto it = std::find(std::begin(kModes), std::end(kModes), m);
    if (it == std::end(kModes)) {
      return fail("deadman.modes: unknown mode '" + m +
                  "' (idle, gamepad, full_body, calibration)");
    }
    f->deadman_modes_ |= 1u << static_cast<unsigned>(it - std::begin(kModes));
  }

  int window = 1;
  if (cfg.moving_average.enabled) {
    window = cfg.moving_average.window > 0
                 ? cfg.moving_average.window
                 : safety_filter::moving_average_window(cfg.moving_average.cutoff_hz,
                                                        cfg.moving_average.input_rate_hz);
  }
  f->ma_ = MovingAverage(n, window);

  KalmanParams kp;
  kp.measurement_var = cfg.kalman.measurement_noise_rad * cfg.kalman.measurement_noise_rad;
  kp.process_noise = cfg.kalman.process_noise;
  kp.constrained = cfg.kalman.constrained;
  for (size_t i = 0; i < n; ++i) {
    KalmanBounds b;
    const auto& l = f->limits_[i];
    b.lo = Eigen::Vector3d(l.lower, -l.v_max, -l.a_max);
    b.hi = Eigen::Vector3d(l.upper, l.v_max, l.a_max);
    f->kf_.emplace_back(kp, b);
  }
  if (cfg.jump.cartesian_enabled) f->tips_ = TipKinematics(profile, cfg.jump.chains);

  f->period_s_ = 1.0 / cfg.command_rate_hz;
  f->period_ns_ = ns(f->period_s_);
  f->hold_ns_ = ns(cfg.watchdog.hold_after_s);
  f->safe_ns_ = ns(cfg.watchdog.safe_after_s);
  f->state_timeout_ns_ = ns(cfg.watchdog.joint_state_timeout_s);
  f->ramp_ns_ = cfg.ramp.enabled ? ns(cfg.ramp.ramp_time_s) : 0;
  f->max_pred_ns_ = ns(cfg.kalman.max_prediction_s);
  f->startup_ns_ = ns(cfg.watchdog.startup_hold_s);

  f->ref_q_.assign(n, 0.0);
  f->ref_valid_.assign(n, 0);
  f->acc_q_.assign(n, 0.0);
  f->acc_valid_.assign(n, 0);
  f->ref_full_.assign(n, 0.0);
  f->scratch_full_.assign(n, 0.0);
  f->ref_tips_.reserve(f->tips_.size());
  f->acc_tips_.reserve(f->tips_.size());
  f->new_tips_.reserve(f->tips_.size());
  f->p_out_.assign(n, 0.0);
  f->v_out_.assign(n, 0.0);
  f->a_out_.assign(n, 0.0);
  f->upd_mono_.assign(n, 0);
  f->upd_src_.assign(n, 0);
  f->targeted_.assign(n, 0);
  f->goal_val_.assign(n * kGoalRing, 0.0);
  f->goal_t_.assign(n * kGoalRing, 0);
  f->goal_head_.assign(n, 0);
  f->goal_count_.assign(n, 0);
  f->goal_q_.assign(n, 0.0);
  f->seen_.assign(n, 0);
  f->q_meas_.assign(n, 0.0);
  f->v_meas_.assign(n, 0.0);
  f->ls_.assign(n, LimiterState{});
  f->cmd_.positions.assign(n, 0.0);
  f->cmd_.velocities.assign(n, 0.0);
  f->ramp_from_.assign(n, 0.0);
  return f;
}

bool SafetyFilter::map_names(const std::vector<std::string>& names,
                             std::vector<std::string>& cache_names, std::vector<size_t>& cache_idx,
                             std::string* unknown) {
  if (names == cache_names) return true;
  std::vector<size_t> idx(names.size());
  std::fill(seen_.begin(), seen_.end(), 0);
  for (size_t k = 0; k < names.size(); ++k) {
    size_t found = n_;
    for (size_t i = 0; i < n_; ++i) {
      if (names_[i] == names[k]) {
        found = i;
        break;
      }
    }
    if (found == n_) {
      if (unknown) *unknown = names[k];
      return false;
    }
    if (seen_[found]) {
      if (unknown) *unknown = "";  // duplicate
      return false;
    }
    seen_[found] = 1;
    idx[k] = found;
  }
  cache_names = names;
  cache_idx = std::move(idx);
  return true;
}

void SafetyFilter::reject(Kind k, Verdict v, std::string why, int64_t now_ns) {
  (void)v;
  count(k);
  last_reject_ns_ = now_ns;
  reject_reason_ = std::move(why);
}

void SafetyFilter::push_goal(size_t i, double q, int64_t now) {
  const size_t slot = i * kGoalRing + goal_head_[i];
  goal_val_[slot] = q;
  goal_t_[slot] = now;
  goal_head_[i] = (goal_head_[i] + 1) % kGoalRing;
  goal_count_[i] = std::min(goal_count_[i] + 1, kGoalRing);
}

bool SafetyFilter::goal_range(size_t i, int64_t now, double& lo, double& hi) const {
  const int64_t since = now - ns(cfg_.limits.goal_window_s);
  lo = 1e300;
  hi = -1e300;
  for (size_t k = 0; k < goal_count_[i]; ++k) {
    const size_t slot =
        i * kGoalRing + (goal_head_[i] + kGoalRing - 1 - k) % kGoalRing;  // newest first
    if (goal_t_[slot] < since && k > 0) break;  // the newest one always counts
    lo = std::min(lo, goal_val_[slot]);
    hi = std::max(hi, goal_val_[slot]);
  }
  return goal_count_[i] > 0;
}

void SafetyFilter::reset_pipeline() {
  std::fill(goal_count_.begin(), goal_count_.end(), 0);
  ma_.reset_all();
  for (auto& k : kf_) k.clear();
  std::fill(targeted_.begin(), targeted_.end(), 0);
  std::fill(upd_mono_.begin(), upd_mono_.end(), 0);
  std::fill(upd_src_.begin(), upd_src_.end(), 0);
}

Verdict SafetyFilter::on_target(const TargetView& t, int64_t now) {
  started(now);
  if (t.robot != robot_) {
    reject(Kind::robot_rejected, Verdict::wrong_robot,
           fmt::format("joint_target for robot '{}', this filter drives '{}'", t.robot, robot_),
           now);
    return Verdict::wrong_robot;
  }
  const size_t m = t.names.size();
  if (m == 0 || t.positions.size() != m || (!t.velocities.empty() && t.velocities.size() != m)) {
    reject(Kind::malformed_rejected, Verdict::malformed,
           fmt::format("joint_target with {} names, {} positions, {} velocities", m,
                       t.positions.size(), t.velocities.size()),
           now);
    return Verdict::malformed;
  }
  std::string unknown;
  if (!map_names(t.names, target_names_, target_idx_, &unknown)) {
    if (unknown.empty()) {
      reject(Kind::malformed_rejected, Verdict::malformed, "joint_target names a joint twice", now);
      return Verdict::malformed;
    }
    reject(Kind::name_rejected, Verdict::unknown_joint,
           fmt::format("joint_target names '{}', which is not a joint of {}", unknown, robot_),
           now);
    return Verdict::unknown_joint;
  }
  for (size_t k = 0; k < m; ++k) {
    const bool bad_v = !t.velocities.empty() && !(std::fabs(t.velocities[k]) <= kAbsurd);
    if (!(std::fabs(t.positions[k]) <= kAbsurd) || bad_v) {  // also false for NaN
      reject(Kind::nan_rejected, Verdict::non_finite,
             fmt::format("joint_target with a non-finite or absurd (beyond {:g}) value for {}",
                         kAbsurd, t.names[k]),
             now);
      return Verdict::non_finite;
    }
  }
  if (!finite(t.tracking_confidence)) {
    reject(Kind::nan_rejected, Verdict::non_finite,
           "joint_target with a non-finite tracking_confidence", now);
    return Verdict::non_finite;
  }
  target_mode_ = t.mode;
  if (cfg_.gate.enabled) {
    const bool low = t.tracking_confidence < cfg_.gate.min_confidence;
    const bool many = t.persons_in_view > static_cast<uint32_t>(cfg_.gate.max_persons);
    if (low || many) {
      gate_hold_ = true;
      gate_reason_ = many ? fmt::format("tracking untrustworthy: {} persons in view (max {})",
                                        t.persons_in_view, cfg_.gate.max_persons)
                          : fmt::format("tracking untrustworthy: confidence {:.2f} < {:.2f}",
                                        t.tracking_confidence, cfg_.gate.min_confidence);
      reject(Kind::gate_rejected, Verdict::gate, gate_reason_, now);
      return Verdict::gate;
    }
  }

  // A stream that was stale starts afresh: no jump reference, filters restart.
  if (last_ref_ns_ == 0 || now - last_ref_ns_ > hold_ns_) {
    std::fill(ref_valid_.begin(), ref_valid_.end(), 0);
    std::fill(acc_valid_.begin(), acc_valid_.end(), 0);
    ref_tips_valid_ = acc_tips_valid_ = false;
    step_frames_ = 0;
    step_hold_ = false;
    // joints never targeted are taken where the robot is commanded now
    for (size_t i = 0; i < n_; ++i) ref_full_[i] = has_cmd_ ? ls_[i].q : q_meas_[i];
  }
  if (last_target_ns_ == 0 || now - last_target_ns_ > hold_ns_) reset_pipeline();
  last_ref_ns_ = now;

  // Jumps (seed 003) are measured against the last ACCEPTED target: a spike and the return from it
  // cost one frame. A step that persists is held (not accepted after one frame): only once
  // jump.settle_frames more targets have stayed at the new level (each within the threshold of the
  // one before) is it accepted, through the activation ramp from the measured state.
  Verdict verdict = Verdict::accepted;
  bool consistent = true;  // within the thresholds of the previous well-formed target
  std::string why;
  for (size_t k = 0; k < m; ++k) {
    const size_t i = target_idx_[k];
    const double q = t.positions[k];
    if (cfg_.jump.joint_enabled) {
      if (acc_valid_[i] && verdict == Verdict::accepted &&
          std::fabs(q - acc_q_[i]) > jump_thr_[i]) {
        verdict = Verdict::joint_jump;
        why = fmt::format("jump of {:.3f} rad on {} (threshold {:.3f})", q - acc_q_[i], names_[i],
                          jump_thr_[i]);
      }
      if (ref_valid_[i] && std::fabs(q - ref_q_[i]) > jump_thr_[i]) consistent = false;
    }
    ref_q_[i] = q;
    ref_valid_[i] = 1;
  }
  // Cartesian jump of the chain tips
  bool have_tips = false;
  if (tips_.size() > 0) {
    scratch_full_ = ref_full_;
    for (size_t k = 0; k < m; ++k) scratch_full_[target_idx_[k]] = t.positions[k];
    if (tips_.tips(scratch_full_, new_tips_)) {
      have_tips = true;
      for (size_t c = 0; c < new_tips_.size(); ++c) {
        if (acc_tips_valid_ && verdict == Verdict::accepted) {
          const double d = (new_tips_[c] - acc_tips_[c]).norm();
          if (d > cfg_.jump.cartesian_threshold_m) {
            verdict = Verdict::cartesian_jump;
            why = fmt::format("{} tip moved {:.3f} m (threshold {:.3f})", tips_.name(c), d,
                              cfg_.jump.cartesian_threshold_m);
          }
        }
        if (ref_tips_valid_ &&
            (new_tips_[c] - ref_tips_[c]).norm() > cfg_.jump.cartesian_threshold_m) {
          consistent = false;
        }
      }
      ref_tips_.swap(new_tips_);
      ref_tips_valid_ = true;
    }
    ref_full_.swap(scratch_full_);
  }
  bool settled = false;
  if (verdict != Verdict::accepted) {
    step_frames_ = (step_frames_ > 0 && consistent) ? step_frames_ + 1 : 1;
    if (step_frames_ >= 2) {
      step_hold_ = true;  // a step that persists: hold
      if (step_frames_ > cfg_.jump.settle_frames) settled = true;
    }
    if (!settled) {
      reject(verdict == Verdict::joint_jump ? Kind::jump_rejected : Kind::cartesian_jump_rejected,
             verdict,
             step_hold_ ? fmt::format("{}; holding until the new level has lasted {} targets", why,
                                      cfg_.jump.settle_frames)
                        : std::move(why),
             now);
      return verdict;
    }
    // the new level lasted: accept it, afresh (filters restarted), through the activation ramp
    count(Kind::step_reengaged);
    reset_pipeline();
    if (mode_ == Mode::following) start_ramp(now);
  }
  step_frames_ = 0;
  step_hold_ = false;
  for (size_t k = 0; k < m; ++k) {
    acc_q_[target_idx_[k]] = t.positions[k];
    acc_valid_[target_idx_[k]] = 1;
  }
  if (have_tips) {
    acc_tips_ = ref_tips_;
    acc_tips_valid_ = true;
  }

  // accepted: moving average -> Kalman filter
  gate_hold_ = false;
  last_target_ns_ = now;
  newest_source_stamp_ = t.source_stamp_ns;
  bool bounded = false;
  for (size_t k = 0; k < m; ++k) {
    const size_t i = target_idx_[k];
    if (upd_mono_[i] != 0 && now - upd_mono_[i] > hold_ns_) {  // this joint's stream was stale
      ma_.reset(i);
      kf_[i].clear();
      goal_count_[i] = 0;
      upd_mono_[i] = 0;
      upd_src_[i] = 0;
    }
    const double y = cfg_.moving_average.enabled ? ma_.push(i, t.positions[k]) : t.positions[k];
    double dt;
    const bool src_ok = upd_src_[i] > 0 && t.source_stamp_ns > upd_src_[i] &&
                        t.source_stamp_ns - upd_src_[i] < 1'000'000'000;
    if (src_ok) {
      dt = static_cast<double>(t.source_stamp_ns - upd_src_[i]) * 1e-9;
    } else if (upd_mono_[i] > 0) {
      dt = static_cast<double>(now - upd_mono_[i]) * 1e-9;
    } else {
      dt = 0;
    }
    dt = std::clamp(dt, 1e-4, 0.5);
    if (cfg_.kalman.enabled) {
      MinJerkKalman& kf = kf_[i];
      if (!kf.initialized() || upd_mono_[i] == 0) {
        kf.reset(y);
      } else if (kf.step(y, dt)) {
        bounded = true;
      }
      if (!kf.state().allFinite()) {  // cannot happen with finite, bounded input; never keep it
        count(Kind::fault);
        kf.reset(y);
      }
      p_out_[i] = kf.state()[0];
      v_out_[i] = kf.state()[1];
      a_out_[i] = kf.state()[2];
    } else {
      const auto& l = limits_[i];
      v_out_[i] = upd_mono_[i] > 0 ? std::clamp((y - p_out_[i]) / dt, -l.v_max, l.v_max) : 0.0;
      p_out_[i] = y;  // clipped (and counted) when the command is made
      a_out_[i] = 0;
    }
    upd_mono_[i] = now;
    push_goal(i, std::clamp(t.positions[k], limits_[i].lower, limits_[i].upper), now);
    upd_src_[i] = t.source_stamp_ns;
    targeted_[i] = 1;
  }
  if (bounded) {
    count(Kind::kalman_bounded);
    last_limit_ns_ = now;
    limit_reason_ = "Kalman estimate projected onto the joint bounds";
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
      if (!ref_valid_[i])
        ref_full_[i] = q;  // joints no target has named yet are where the robot is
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
  if (!has_state_) return Mode::waiting_robot;
  if (latch_.latched()) return Mode::estop;
  if (!latch_.enabled()) return Mode::disabled;
  if (deadman_applies() && !deadman_.held(now)) return Mode::deadman;
  if (now - last_state_ns_ > state_timeout_ns_) return Mode::robot_stale;
  if (last_target_ns_ == 0 || now - start_ns_ < startup_ns_) return Mode::waiting_target;
  if (gate_hold_ || step_hold_) return Mode::holding;
  const int64_t age = now - last_target_ns_;
  if (safe_ns_ > 0 && age > safe_ns_) return Mode::safe_posture;
  if (age > hold_ns_) return Mode::holding;
  return Mode::following;
}

void SafetyFilter::set_mode(Mode m, int64_t now) {
  if (m == mode_) return;
  switch (m) {
    case Mode::following:
      // Joints not targeted since the stream (re)started keep their last command.
      for (size_t i = 0; i < n_; ++i) {
        if (!targeted_[i]) goal_q_[i] = ls_[i].q;
      }
      start_ramp(now);
      break;
    case Mode::holding:
      if (!gate_hold_) count(Kind::stale_hold);
      break;
    case Mode::safe_posture: count(Kind::safe_posture); break;
    case Mode::deadman: count(Kind::deadman); break;
    case Mode::robot_stale: count(Kind::joint_state_stale); break;
    default: break;
  }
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
    dt = std::min(static_cast<double>(now - last_cmd_ns_) * 1e-9, 3 * period_s_);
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
    in.meas_age = static_cast<double>(now - last_state_ns_) * 1e-9;
    in.loop_delay = cfg_.limits.loop_delay_s;
    const bool following = mode_ == Mode::following;
    const bool ramp = following && ramping(now);
    if (following && !ramp) ramp_active_ = false;
    double s = 1, ds = 0;
    if (ramp) {
      const double u = std::clamp(
          static_cast<double>(now - ramp_t0_ns_) / static_cast<double>(ramp_ns_), 0.0, 1.0);
      s = u * u * (3 - 2 * u);
      ds = 6 * u * (1 - u) / (static_cast<double>(ramp_ns_) * 1e-9);
    }
    uint8_t flags_all = 0;
    size_t first_limited = n_;
    bool clipped_goal = false;  // a target beyond the position limits
    for (size_t i = 0; i < n_; ++i) {
      double p, v;
      in.speed_scale = 1.0;
      if (following) {
        if (targeted_[i]) {
          // The estimate extrapolated to now; beyond the prediction horizon the goal stands still.
          const int64_t age = now - upd_mono_[i];
          const double tau = static_cast<double>(std::clamp<int64_t>(age, 0, max_pred_ns_)) * 1e-9;
          p = p_out_[i] + v_out_[i] * tau + 0.5 * a_out_[i] * tau * tau;
          v = age > max_pred_ns_ ? 0.0 : v_out_[i] + a_out_[i] * tau;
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
      if (following && targeted_[i] && goal_range(i, now, in.goal_lo, in.goal_hi)) {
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
      limit_reason_ = fmt::format("{} {}", names_[first_limited],
                                  (flags_all & kLimitPosition)   ? "position limited"
                                  : (flags_all & kLimitVelocity) ? "velocity limited"
                                  : (flags_all & kLimitAcceleration)
                                      ? "acceleration limited"
                                      : "braked not to overshoot the recent targets");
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

uint8_t SafetyFilter::compute_code(int64_t now) const {
  switch (mode_) {
    case Mode::waiting_robot: return kStale;
    case Mode::estop: return kEstopped;
    case Mode::disabled: return kHolding;
    case Mode::deadman: return kDeadman;
    case Mode::robot_stale: return kStale;
    case Mode::safe_posture: return kStale;
    case Mode::holding: return kHolding;
    case Mode::waiting_target: return kHolding;
    case Mode::following: break;
  }
  if (last_reject_ns_ != 0 && now - last_reject_ns_ < kRecentNs) return kRejected;
  if (ramping(now)) return kLimited;
  if (last_limit_ns_ != 0 && now - last_limit_ns_ < kRecentNs) return kLimited;
  return kOk;
}

std::string SafetyFilter::reason(int64_t now) const {
  const double age = last_target_ns_ == 0 ? 0.0 : static_cast<double>(now - last_target_ns_) * 1e-9;
  switch (mode_) {
    case Mode::waiting_robot: return "waiting for robot/joint_state (nothing is commanded)";
    case Mode::estop:
      return fmt::format("e-stop engaged{}{}; holding the measured position until a reset",
                         latch_.source().empty() ? "" : " by " + latch_.source(),
                         latch_.reason().empty() ? "" : ": " + latch_.reason());
    case Mode::disabled:
      if (!reset_by_.empty())
        return "e-stop reset by " + reset_by_ + ": holding until an operator's enable";
      return "not enabled: holding until an operator's enable (safety_estop --set action=enable)";
    case Mode::deadman:
      return fmt::format("deadman '{}' released{}: holding", cfg_.deadman.button,
                         deadman_.live_pads(now) == 0 ? " (no live gamepad)" : "");
    case Mode::robot_stale:
      return fmt::format("robot/joint_state stale for {:.2f} s: holding",
                         static_cast<double>(now - last_state_ns_) * 1e-9);
    case Mode::safe_posture:
      return fmt::format("no fresh joint_target for {:.2f} s: moving to posture '{}'", age,
                         safe_name_);
    case Mode::holding:
      if (gate_hold_) return gate_reason_ + ": holding";
      if (step_hold_) return "rejected: " + reject_reason_;
      return fmt::format("no fresh joint_target for {:.2f} s: holding", age);
    case Mode::waiting_target:
      if (now - start_ns_ < startup_ns_) return "starting: holding the start position";
      return "waiting for the first joint_target: holding the start position";
    case Mode::following: break;
  }
  if (last_reject_ns_ != 0 && now - last_reject_ns_ < kRecentNs)
    return "rejected: " + reject_reason_;
  if (ramping(now)) {
    return fmt::format("activation ramp {:.2f}/{:.2f} s",
                       static_cast<double>(now - ramp_t0_ns_) * 1e-9,
                       static_cast<double>(ramp_ns_) * 1e-9);
  }
  if (last_limit_ns_ != 0 && now - last_limit_ns_ < kRecentNs) return "limited: " + limit_reason_;
  return "following";
}

uint64_t SafetyFilter::interventions() const {
  uint64_t s = 0;
  for (auto c : counters_) s += c;
  return s;
}

bool SafetyFilter::on_walk_target(std::string_view robot, double fwd, double side, double turn,
                                  int64_t source_stamp_ns, int64_t now) {
  if (robot != robot_ || !finite(fwd) || !finite(side) || !finite(turn)) {
    count(Kind::walk_rejected);
    last_reject_ns_ = now;
    reject_reason_ = robot != robot_ ? fmt::format("walk_target for robot '{}'", robot)
                                     : std::string("walk_target with a non-finite value");
    return false;
  }
  const double lim[3] = {cfg_.walk.max_forward_mps, cfg_.walk.max_side_mps,
                         cfg_.walk.max_turn_radps};
  const double in[3] = {fwd, side, turn};
  bool clipped = false;
  for (int k = 0; k < 3; ++k) {
    walk_.target[k] = std::clamp(in[k], -lim[k], lim[k]);
    clipped = clipped || walk_.target[k] != in[k];
  }
  if (clipped) count(Kind::walk_clipped);
  walk_.target_ns = now;
  walk_.source_stamp_ns = source_stamp_ns;
  return true;
}

std::optional<WalkOutput> SafetyFilter::walk(int64_t now) {
  if (!has_state_) return std::nullopt;
  // Zeroed on e-stop, deadman, a robot state that stopped, untrustworthy tracking, or a stale
  // walk stream. (Stale joint targets alone do not stop walking: the gamepad mode walks without
  // them.)
  const bool allowed = !latch_.latched() && latch_.enabled() &&
                       !(deadman_applies() && !deadman_.held(now)) &&
                       now - last_state_ns_ <= state_timeout_ns_ && !gate_hold_ &&
                       walk_.target_ns != 0 && now - walk_.target_ns <= ns(cfg_.walk.timeout_s);
  const double dt =
      walk_.last_step_ns == 0
          ? period_s_
          : std::clamp(static_cast<double>(now - walk_.last_step_ns) * 1e-9, 0.0, 0.1);
  walk_.last_step_ns = now;
  if (!allowed) {
    walk_.out[0] = walk_.out[1] = walk_.out[2] = 0;
  } else {
    const double acc[3] = {cfg_.walk.max_linear_accel_mps2, cfg_.walk.max_linear_accel_mps2,
                           cfg_.walk.max_turn_accel_radps2};
    for (int k = 0; k < 3; ++k) {
      walk_.out[k] =
          std::clamp(walk_.target[k], walk_.out[k] - acc[k] * dt, walk_.out[k] + acc[k] * dt);
    }
  }
  WalkOutput o;
  o.forward_mps = walk_.out[0];
  o.side_mps = walk_.out[1];
  o.turn_radps = walk_.out[2];
  o.source_stamp_ns = walk_.source_stamp_ns;
  return o;
}

}  // namespace mimic::safety_filter
