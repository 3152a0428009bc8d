// Property tests: thousands of random target streams (random, NaN, inf, jumping, stale, partial,
// unknown names, untrustworthy tracking, e-stops, deadman releases), over random configurations.
// Every command is checked (sim.hpp): finite, inside the position limits, velocity field within
// v_max, never further from the measured position than v_max*(T + age); and with a robot that
// executes its commands, the command sequence itself never exceeds v_max or a_max (e-stop excepted:
// it holds the measured position at once, by design).
#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <random>

#include "overshoot_oracle.hpp"
#include "sim.hpp"

namespace mimic::safety_filter {
namespace {

using test::estop_msg;
using test::FakeRobot;
using test::kMs;
using test::Sim;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

SafetyFilterConfig random_config(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  SafetyFilterConfig c;
  c.moving_average.enabled = u(rng) < 0.7;
  c.moving_average.input_rate_hz = u(rng) < 0.5 ? 30 : 120;
  c.kalman.enabled = u(rng) < 0.7;
  c.kalman.constrained = u(rng) < 0.8;
  c.kalman.process_noise = std::pow(10.0, 2 + 5 * u(rng));
  c.ramp.enabled = u(rng) < 0.8;
  c.ramp.ramp_time_s = 0.05 + u(rng);
  c.jump.joint_enabled = u(rng) < 0.5;
  c.jump.cartesian_enabled = u(rng) < 0.5;
  c.gate.enabled = u(rng) < 0.8;
  c.limits.velocity_scale = u(rng) < 0.5 ? 1.0 : 0.1 + 0.9 * u(rng);
  c.limits.acceleration_scale = u(rng) < 0.5 ? 1.0 : 0.1 + 0.9 * u(rng);
  c.limits.position_margin_rad = u(rng) < 0.7 ? 0.0 : 0.1 * u(rng);
  c.limits.loop_delay_s = u(rng) < 0.5 ? 0.03 : 0.1 * u(rng);
  c.watchdog.hold_after_s = 0.05 + 0.3 * u(rng);
  c.watchdog.safe_after_s = u(rng) < 0.2 ? 0.0 : c.watchdog.hold_after_s + 0.2 + 1.5 * u(rng);
  c.watchdog.safe_posture = u(rng) < 0.5 ? "" : (u(rng) < 0.5 ? "crouch" : "sit");
  c.watchdog.safe_velocity_scale = 0.05 + 0.95 * u(rng);
  c.deadman.button = u(rng) < 0.3 ? "right_shoulder" : "";
  c.deadman.modes = {};  // in every mode (the targets here carry no mode)
  c.command_rate_hz = u(rng) < 0.7 ? 100 : (u(rng) < 0.5 ? 50 : 200);
  return c;
}

struct StreamStats {
  size_t cases = 0, targets = 0, commands = 0, accepted = 0, rejected = 0;
  double worst_accel = 0, worst_window = 0;
};

// One random stream of n targets against one random configuration.
void run_case(uint64_t seed, FakeRobot::Model model, size_t n, StreamStats& stats,
              const std::string& profile = "nao_v5") {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  SafetyFilterConfig cfg = random_config(rng);
  if (profile != "nao_v5") cfg.watchdog.safe_posture = "";  // crouch / sit are NAO postures
  Sim sim(cfg, profile);
  sim.robot.model = model;
  sim.robot.lag_speed_fraction = 0.05 + 0.5 * u(rng);
  sim.strict_dynamics = true;  // every robot model: the window is soft, the command never snaps
  sim.tick_period = static_cast<int64_t>(1e9 / cfg.command_rate_hz);
  sim.robot_period = sim.tick_period;  // the command period is the robot's control period
  const size_t joints = sim.n();
  const auto& lim = sim.sut->limits();
  // a smooth random walk inside (and a little beyond) the limits, with every kind of bad sample
  std::vector<double> q = sim.robot.q, vel(joints, 0.0);
  bool deadman_held = u(rng) < 0.5;
  sim.start();
  const double interval_ms = cfg.moving_average.input_rate_hz > 60 ? 8.3 : 33.3;
  for (size_t k = 0; k < n; ++k) {
    const double r = u(rng);
    // time to the next target: regular with jitter, sometimes a burst, sometimes a stale gap
    double gap_ms = interval_ms * (0.5 + u(rng));
    if (r < 0.03)
      gap_ms = 100 + 3000 * u(rng);
    else if (r < 0.08)
      gap_ms = 0.2 * u(rng);
    sim.advance(static_cast<int64_t>(gap_ms * 1e6));
    if (model == FakeRobot::Model::frozen && u(rng) < 0.01) sim.report_state = !sim.report_state;
    if (u(rng) < 0.01) sim.sut->on_estop(estop_msg(true, false), sim.now);
    if (u(rng) < 0.02)
      sim.sut->on_estop(estop_msg(false, true, u(rng) < 0.8), sim.now);  // reset (+ enable)
    if (!cfg.deadman.button.empty()) {
      if (u(rng) < 0.03) deadman_held = !deadman_held;
      if (u(rng) < 0.9) sim.sut->on_gamepad(1, true, deadman_held ? 1u << 10 : 0u, sim.now);
    }
    // the next target
    const double kind = u(rng);
    std::vector<std::string> names = sim.names;
    for (size_t i = 0; i < joints; ++i) {
      vel[i] = std::clamp(vel[i] + (u(rng) - 0.5) * 4.0, -6.0, 6.0);
      q[i] = std::clamp(q[i] + vel[i] * gap_ms * 1e-3, lim[i].lower - 0.3, lim[i].upper + 0.3);
    }
    std::vector<double> t = q;
    double conf = 1.0;
    uint32_t persons = 1;
    if (kind < 0.05) {
      t[static_cast<size_t>(u(rng) * static_cast<double>(joints))] = kNaN;
    } else if (kind < 0.08) {
      t[static_cast<size_t>(u(rng) * static_cast<double>(joints))] = u(rng) < 0.5 ? kInf : -kInf;
    } else if (kind < 0.15) {  // a jump anywhere in (or beyond) the range
      const size_t i = static_cast<size_t>(u(rng) * static_cast<double>(joints));
      t[i] = lim[i].lower - 1 + (lim[i].upper - lim[i].lower + 2) * u(rng);
    } else if (kind < 0.18) {  // random everything
      for (size_t i = 0; i < joints; ++i)
        t[i] = lim[i].lower - 1 + (lim[i].upper - lim[i].lower + 2) * u(rng);
    } else if (kind < 0.20) {
      names[static_cast<size_t>(u(rng) * static_cast<double>(joints))] = "NoSuchJoint";
    } else if (kind < 0.23) {
      conf = u(rng) * 0.6;
    } else if (kind < 0.25) {
      persons = 2 + static_cast<uint32_t>(u(rng) * 3);
    } else if (kind < 0.30) {  // huge values
      t[static_cast<size_t>(u(rng) * static_cast<double>(joints))] =
          (u(rng) < 0.5 ? -1 : 1) * 1e300;
    }
    if (u(rng) < 0.2) {  // a subset of the joints (e.g. only the head)
      const size_t m = 1 + static_cast<size_t>(u(rng) * static_cast<double>(joints - 1));
      names.resize(m);
      t.resize(m);
    }
    const Verdict v = sim.target(names, t, conf, persons);
    (v == Verdict::accepted ? stats.accepted : stats.rejected)++;
    sim.command();
    if (::testing::Test::HasFatalFailure() || ::testing::Test::HasNonfatalFailure()) {
      ADD_FAILURE() << "seed " << seed << " target " << k;
      return;
    }
  }
  // and then silence: the filter stops and holds (or reaches its safe posture)
  sim.sut->on_estop(estop_msg(false, true, true), sim.now);
  double stop_s = 0;  // the longest controlled stop: v_max / a_max
  for (const auto& l : lim) stop_s = std::max(stop_s, l.v_max / l.a_max);
  sim.advance(static_cast<int64_t>((cfg.watchdog.hold_after_s + stop_s + 0.1) * 1e9));
  if (cfg.watchdog.safe_after_s == 0 && sim.sut->mode() == Mode::holding) {
    const auto held = sim.latest;
    sim.advance(500 * kMs);
    for (size_t i = 0; i < joints; ++i) {
      EXPECT_NEAR(sim.latest[i], held[i], 1e-12)
          << "seed " << seed << ": holding means not moving, " << sim.names[i] << " "
          << sim.sut->reason(sim.now);
    }
  }
  stats.targets += n;
  stats.commands += sim.commands;
  stats.worst_accel = std::max(stats.worst_accel, sim.worst_accel);
  stats.worst_window = std::max(stats.worst_window, sim.worst_window);
  ++stats.cases;
}

// Under ASan (a -O0 build about 40x slower) a tenth of the streams, so the suite stays inside its
// timeout; the release build runs all of them.
#if defined(__SANITIZE_ADDRESS__)
constexpr uint64_t kDivisor = 10;
#else
constexpr uint64_t kDivisor = 1;
#endif

TEST(SafetyFilterPropertyTest, RandomStreamsWithARobotThatExecutesEveryCommandStayWithinAllLimits) {
  StreamStats stats;
  for (uint64_t seed = 1; seed <= 1500 / kDivisor; ++seed) {
    run_case(seed, FakeRobot::Model::exact, 150, stats);
    if (HasFailure()) break;
  }
  std::printf(
      "[property] exact robot: %zu streams, %zu targets (%zu accepted, %zu rejected), %zu "
      "commands; "
      "largest |dv/dt| / a_max = %.6f\n",
      stats.cases, stats.targets, stats.accepted, stats.rejected, stats.commands,
      stats.worst_accel);
  EXPECT_EQ(stats.cases, 1500u / kDivisor);
  EXPECT_LE(stats.worst_accel, 1.0 + 1e-6);
}

TEST(SafetyFilterPropertyTest,
     RandomStreamsWithALaggingOrSilentRobotStayWithinPositionAndMeasuredWindow) {
  StreamStats stats;
  for (uint64_t seed = 10001; seed <= 10000 + 800 / kDivisor; ++seed) {
    run_case(seed, seed % 4 == 0 ? FakeRobot::Model::frozen : FakeRobot::Model::lagging, 150,
             stats);
    if (HasFailure()) break;
  }
  std::printf(
      "[property] lagging / frozen robot: %zu streams, %zu targets, %zu commands; largest |dv/dt| "
      "/ a_max = "
      "%.6f; largest excess beyond the measured window = %.3f of the stop allowance\n",
      stats.cases, stats.targets, stats.commands, stats.worst_accel, stats.worst_window);
  EXPECT_EQ(stats.cases, 800u / kDivisor);
  EXPECT_LE(stats.worst_accel, 1.0 + 1e-6) << "the measured window never makes the command snap";
}

TEST(SafetyFilterPropertyTest, RandomStreamsOnTheHeadAndBimanualProfilesStayWithinAllLimits) {
  StreamStats stats;
  for (uint64_t seed = 20001; seed <= 20000 + 400 / kDivisor; ++seed) {
    run_case(seed, seed % 3 == 0 ? FakeRobot::Model::lagging : FakeRobot::Model::exact, 150, stats,
             seed % 2 == 0 ? "head_2dof" : "bimanual");
    if (HasFailure()) break;
  }
  std::printf("[property] head_2dof + bimanual: %zu streams, %zu targets, %zu commands\n",
              stats.cases, stats.targets, stats.commands);
  EXPECT_EQ(stats.cases, 400u / kDivisor);
}

// No overshoot on fast goal reversals (docs/safety.md, stage 6, constraint 6): targets that move
// at up to v_max and reverse abruptly (triangle waves with random early reversals), on several
// joints, through random chain configurations. While following (not ramping), once a command is
// inside the range of the targets of the last 2 x goal_window_s (widened by goal_overshoot_rad) and
// can stop inside it, no later command leaves it. Without the bound the follower overshot such
// reversals by up to ~0.35 rad.
TEST(SafetyFilterPropertyTest, ReversingGoalsAreNeverOvershotByMoreThanTheTolerance) {
  const char* const kJoints[] = {"HeadYaw",       "HeadPitch",  "LShoulderPitch",
                                 "RShoulderRoll", "LElbowRoll", "RElbowYaw"};
  double worst = 0;  // largest excess beyond the range, rad
  size_t checked = 0, streams = 0;
  for (uint64_t seed = 30001; seed <= 30000 + 300 / kDivisor; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    SafetyFilterConfig cfg;
    cfg.kalman.enabled = u(rng) < 0.7;
    cfg.moving_average.enabled = u(rng) < 0.7;
    cfg.moving_average.input_rate_hz = u(rng) < 0.5 ? 30 : 120;
    cfg.ramp.ramp_time_s = 0.2;
    cfg.jump.joint_enabled = cfg.jump.cartesian_enabled =
        false;  // fast reversals are not jumps here
    Sim sim(cfg);
    sim.start();
    const auto& lim = sim.sut->limits();
    std::vector<size_t> idx;
    for (const char* j : kJoints) idx.push_back(sim.index(j));
    // the test's range: targets of twice the filter's window (a turning point stays in it long
    // after the command has come back; the filter's own range may shrink under a command that is
    // braking)
    mimic::test::OvershootOracle oracle(idx, 2 * cfg.limits.goal_window_s,
                                        cfg.limits.goal_overshoot_rad);
    sim.on_command = [&](const Command& c) {
      const bool following = sim.sut->mode() == Mode::following && !sim.sut->ramping(sim.now);
      EXPECT_LE(oracle.command(c, following, lim, sim.now), 1e-9)
          << "seed " << seed << " " << oracle.first_failure();
    };
    auto q = sim.robot.q;
    std::vector<double> dir(idx.size()), speed(idx.size()), centre(idx.size()), amp(idx.size());
    for (size_t k = 0; k < idx.size(); ++k) {
      const auto& l = lim[idx[k]];
      dir[k] = u(rng) < 0.5 ? -1 : 1;
      speed[k] = l.v_max * (0.3 + 0.7 * u(rng));
      centre[k] = 0.5 * (l.lower + l.upper);
      amp[k] = 0.5 * (l.upper - l.lower) * (0.2 + 0.7 * u(rng));
      q[idx[k]] = centre[k];
    }
    const double dt_s = 1.0 / cfg.moving_average.input_rate_hz;
    for (int n = 0; n < static_cast<int>(3.0 / dt_s); ++n) {
      for (size_t k = 0; k < idx.size(); ++k) {
        double& x = q[idx[k]];
        x += dir[k] * speed[k] * dt_s;
        if (x > centre[k] + amp[k] || x < centre[k] - amp[k] || u(rng) < 0.05)
          dir[k] = -dir[k];  // reversals
        x = std::clamp(x, centre[k] - amp[k], centre[k] + amp[k]);
      }
      oracle.target(sim.now, q, lim);
      sim.target_and_command(q);
      if (HasFailure()) return;
      sim.advance(static_cast<int64_t>(dt_s * 1e9));
    }
    worst = std::max(worst, oracle.worst());
    checked += oracle.checked();
    ++streams;
  }
  std::printf(
      "[property] reversing goals: %zu streams, %zu joint-commands checked; largest overshoot "
      "beyond "
      "the recent targets' range + %.3f rad: %.2e rad\n",
      streams, checked, SafetyFilterConfig{}.limits.goal_overshoot_rad, worst);
  EXPECT_EQ(streams, 300u / kDivisor);
  EXPECT_GT(checked, 1000u);
}

}  // namespace
}  // namespace mimic::safety_filter
