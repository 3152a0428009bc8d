#pragma once
// Drives a SafetyFilter in simulated time with a fake robot, and checks every command against the
// limits (the properties of docs/safety.md, "What is guaranteed").
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mimic/safety_filter/filter.hpp"

namespace mimic::safety_filter::test {

inline robot_model::RobotProfile load_profile(const std::string& id = "nao_v5") {
  auto p = robot_model::RobotProfile::load_by_id(id);
  if (!p) throw std::runtime_error(p.error().message);
  return std::move(*p);
}

constexpr int64_t kMs = 1'000'000;

// A message on safety/estop (stamped 1: after the filter's start, whose wall time is 0 here).
inline EStopEvent estop_msg(bool engage, bool reset, bool enable = false,
                            std::string_view source = "test", std::string_view reason = "") {
  return EStopEvent{engage, reset, enable, source, reason, 1};
}
constexpr double kEps = 1e-9;

// The robot: every robot period it moves to the latest command (exactly, like the kinematic
// backend with generous limits) or towards it at a fraction of the velocity limit (a lagging
// robot), and reports its state at once.
// q with joint i set to v.
inline std::vector<double> with(std::vector<double> q, size_t i, double v) {
  q[i] = v;
  return q;
}

struct FakeRobot {
  enum class Model { exact, lagging, frozen };
  Model model = Model::exact;
  double lag_speed_fraction = 0.3;
  std::vector<double> q, v;
};

class Sim {
 public:
  explicit Sim(SafetyFilterConfig cfg = {}, const std::string& profile = "nao_v5")
      : profile_(load_profile(profile)), cfg_(std::move(cfg)) {
    auto f = SafetyFilter::create(profile_, cfg_);
    if (!f) throw std::runtime_error(f.error().message);
    sut = std::move(*f);
    names = profile_.joint_names();
    robot.q = profile_.posture("").value();
    robot.v.assign(names.size(), 0.0);
    last_robot_ = last_cmd_ = now;
  }
  // The robot reports its state and the filter commands once (what happens at start-up).
  // Then it waits out the start-up hold (watchdog.startup_hold_s), ticking, and the operator
  // enables motion (with enable = false the filter stays disabled).
  const Command* start(bool enable = true) {
    send_state();
    const Command* c = command();
    advance(static_cast<int64_t>(cfg_.watchdog.startup_hold_s * 1e9));
    if (enable) sut->on_estop(estop_msg(false, false, true, "operator"), now);
    return c;
  }

  const robot_model::RobotProfile& profile() const { return profile_; }
  size_t n() const { return names.size(); }
  size_t index(const std::string& j) const { return *profile_.index(j); }

  void send_state() {
    sut->on_joint_state({profile_.id(), names, robot.q, robot.v}, now);
    last_state_t_ = now;
  }

  // Advances time to t, running robot cycles (every robot_period) and filter ticks (every command
  // period, when no command went out for that long) on the way; checks every command.
  void advance_to(int64_t t) {
    while (true) {
      const int64_t next_robot = last_robot_ + robot_period;
      const int64_t next_tick = last_cmd_ + tick_period;
      const int64_t next = std::min(next_robot, next_tick);
      if (next >= t) break;  // what happens at t is the caller's (a target and its command)
      now = next;
      if (next == next_robot) robot_cycle();
      if (now - last_cmd_ >= tick_period) command();
    }
    now = t;
  }
  void advance(int64_t dt_ns) { advance_to(now + dt_ns); }

  // One command at the current time (what the node does after a target or at a tick).
  const Command* command() {
    const Command* c = sut->command(now);
    last_cmd_ = now;
    if (c != nullptr) {
      check(*c);
      latest = c->positions;
      ++commands;
      if (on_command) on_command(*c);
    }
    return c;
  }

  Verdict target(const std::vector<std::string>& tn, const std::vector<double>& tq,
                 double conf = 1.0, uint32_t persons = 1, int64_t stamp = 0) {
    static const std::vector<double> none;
    return sut->on_target(
        {profile_.id(), tn, tq, none, conf, persons, stamp == 0 ? now : stamp, target_mode}, now);
  }
  // n targets of q (each followed by its command), one every period_ns
  void stream(const std::vector<double>& q, int n, int64_t period_ns = 33 * kMs) {
    for (int k = 0; k < n; ++k) {
      target_and_command(q);
      advance(period_ns);
    }
  }
  uint8_t target_mode = 0;                         // JointTarget.mode of the targets sent (MODE_*)
  std::function<void(const Command&)> on_command;  // called with every command, after the checks
  // A full-vector target followed by the command it triggers.
  Verdict target_and_command(const std::vector<double>& tq, double conf = 1.0,
                             uint32_t persons = 1) {
    const Verdict v = target(names, tq, conf, persons);
    command();
    return v;
  }

  void robot_cycle() {
    last_robot_ = now;
    if (!latest.empty()) {
      for (size_t i = 0; i < n(); ++i) {
        const auto& l = sut->limits()[i];
        switch (robot.model) {
          case FakeRobot::Model::exact:
            robot.v[i] = (latest[i] - robot.q[i]) / (static_cast<double>(robot_period) * 1e-9);
            robot.q[i] = latest[i];
            break;
          case FakeRobot::Model::lagging: {
            const double step =
                l.v_max * robot.lag_speed_fraction * static_cast<double>(robot_period) * 1e-9;
            const double d = std::clamp(latest[i] - robot.q[i], -step, step);
            robot.q[i] += d;
            robot.v[i] = d / (static_cast<double>(robot_period) * 1e-9);
            break;
          }
          case FakeRobot::Model::frozen: robot.v[i] = 0; break;
        }
      }
    }
    if (report_state) send_state();
  }

  // ---- the properties ----
  void check(const Command& c) {
    ASSERT_EQ(c.positions.size(), n());
    ASSERT_EQ(c.velocities.size(), n());
    const double T = sut->command_period_s();
    const double meas_age = static_cast<double>(now - last_state_at()) * 1e-9;
    const auto& meas = sut->measured();
    const bool estop = sut->mode() == Mode::estop;
    const double dt = prev_.empty() ? 0.0 : static_cast<double>(now - prev_t_) * 1e-9;
    for (size_t i = 0; i < n(); ++i) {
      const auto& l = sut->limits()[i];
      const double q = c.positions[i], v = c.velocities[i];
      ASSERT_TRUE(std::isfinite(q) && std::isfinite(v)) << names[i];
      EXPECT_GE(q, l.lower - kEps) << names[i];
      EXPECT_LE(q, l.upper + kEps) << names[i];
      EXPECT_LE(std::fabs(v), l.v_max + kEps) << names[i];
      // never further from the (latest) measured position than the largest measured window
      // (v_max (T + age) + v_max loop_delay, age <= T) plus the distance to stop at a_max from
      // v_max relative to the robot (the window is soft: the command brakes toward it, it never
      // snaps)
      const double w_max =
          l.v_max * (T + std::min(meas_age, T)) + l.v_max * cfg_.limits.loop_delay_s;
      const double stop = l.v_max * l.v_max / (2 * l.a_max) + l.v_max * T;
      EXPECT_LE(std::fabs(q - meas[i]), w_max + stop + kEps)
          << names[i] << " measured " << meas[i] << " age " << meas_age;
      worst_window = std::max(
          worst_window, (std::fabs(q - meas[i]) - std::min(std::fabs(q - meas[i]), w_max)) / stop);
      if (strict_dynamics && !prev_.empty() && !estop && !prev_estop_ && dt > 0 &&
          dt <= 3 * T + 1e-12) {
        const double vel = (q - prev_[i]) / dt;
        EXPECT_LE(std::fabs(vel), l.v_max + kEps / dt) << names[i] << " at " << now;
        // each interval's velocity belongs to its midpoint: two are (dt_prev + dt) / 2 apart (as
        // finite differences over the stamps see them: mimic monitor)
        const double span = prev_dt_ > 0 ? 0.5 * (prev_dt_ + dt) : dt;
        EXPECT_LE(std::fabs(vel - prev_v_[i]), l.a_max * span + 1e-7)
            << names[i] << " at " << now << " dt " << dt << " mode " << mode_name(sut->mode())
            << " overrides " << sut->counter(Kind::limit_override) << " q " << q << " prev "
            << prev_[i] << " meas " << meas[i];
        if (dt >= 1e-4)
          worst_accel = std::max(worst_accel, std::fabs(vel - prev_v_[i]) / span / l.a_max);
      }
    }
    if (!prev_.empty() && dt > 0) {
      for (size_t i = 0; i < n(); ++i) prev_v_[i] = (c.positions[i] - prev_[i]) / dt;
      prev_dt_ = dt;
    } else {
      prev_v_.assign(n(), 0.0);
      if (!prev_.empty()) prev_v_ = c.velocities;
      prev_dt_ = 0;
    }
    if (estop) {
      prev_v_.assign(n(), 0.0);
      prev_dt_ = 0;
    }
    prev_ = c.positions;
    prev_t_ = now;
    prev_estop_ = estop;
  }
  int64_t last_state_at() const { return last_state_t_; }

  std::unique_ptr<SafetyFilter> sut;
  std::vector<std::string> names;
  FakeRobot robot;
  std::vector<double> latest;
  int64_t now = 1'000'000'000;
  int64_t robot_period = 10 * kMs;
  int64_t tick_period = 10 * kMs;
  bool report_state = true;
  bool strict_dynamics = true;  // velocity / acceleration of the command sequence
  double worst_accel = 0;       // largest |dv/dt| / a_max seen
  double worst_window = 0;      // largest excess beyond the window / the stop allowance
  size_t commands = 0;

 private:
  robot_model::RobotProfile profile_;
  SafetyFilterConfig cfg_;
  int64_t last_robot_ = 0, last_cmd_ = 0, last_state_t_ = 0;
  std::vector<double> prev_, prev_v_;
  int64_t prev_t_ = 0;
  double prev_dt_ = 0;  // the interval that set prev_v_ (0: none)
  bool prev_estop_ = false;
};

}  // namespace mimic::safety_filter::test
