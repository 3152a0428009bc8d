// The constrained-state Kalman filter (seed 004, eqs. 2-5) against a literal implementation of the
// paper's equations over the stacked state of all joints, on real recorded motion (CMU 01_01 as NAO
// joint angles at 30 Hz); and the lag it adds versus the moving average alone, by
// cross-correlation.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <numeric>
#include <random>

#include "mimic/safety_filter/filter.hpp"
#include "mimic/safety_filter/kalman.hpp"
#include "mimic/safety_filter/moving_average.hpp"
#include "overshoot_oracle.hpp"
#include "recorded_motion.hpp"

namespace mimic::safety_filter {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

robot_model::RobotProfile nao() {
  auto p = robot_model::RobotProfile::load_by_id("nao_v5");
  if (!p) throw std::runtime_error(p.error().message);
  return std::move(*p);
}

struct Recorded {
  robot_model::RobotProfile profile = nao();
  test::JointTrajectory traj;
  Recorded() {
    auto t = test::recorded_nao_trajectory(profile);
    if (!t) throw std::runtime_error(t.error().message);
    traj = std::move(*t);
  }
  size_t joints() const { return traj.names.size(); }
  const robot_model::JointInfo& info(size_t j) const {
    return profile.joints()[*profile.index(traj.names[j])];
  }
};

// Moving average (N = 3) of every joint: the Kalman filter's input in the chain.
std::vector<std::vector<double>> prefiltered(const Recorded& r, int window) {
  MovingAverage ma(r.joints(), window);
  std::vector<std::vector<double>> out;
  for (const auto& s : r.traj.samples) {
    std::vector<double> y(s.size());
    for (size_t j = 0; j < s.size(); ++j) y[j] = ma.push(j, s[j]);
    out.push_back(y);
  }
  return out;
}

// The paper's model over all n joints at once: x = [theta(n); omega(n); alpha(n)] (eq. 2).
struct Stacked {
  size_t n;
  double dt, q, r;
  MatrixXd A, C, Q, R;
  Stacked(size_t n_, double dt_, double q_, double r_) : n(n_), dt(dt_), q(q_), r(r_) {
    const MatrixXd I = MatrixXd::Identity(n, n), Z = MatrixXd::Zero(n, n);
    A.resize(3 * n, 3 * n);
    A << I, dt * I, 0.5 * dt * dt * I, Z, I, dt * I, Z, Z, I;
    C.resize(n, 3 * n);
    C << I, Z, Z;
    Q = MatrixXd::Zero(3 * n, 3 * n);
    Q.bottomRightCorner(n, n) = q * dt * I;  // noise on the acceleration only (eq. 2)
    R = r * I;
  }
  // The initial estimate MinJerkKalman::reset() uses: at y0, at rest.
  void initial(const std::vector<double>& y0, VectorXd& x, MatrixXd& P) const {
    x = VectorXd::Zero(3 * n);
    P = MatrixXd::Zero(3 * n, 3 * n);
    for (size_t j = 0; j < n; ++j) {
      x[j] = y0[j];
      P(j, j) = r;
      P(n + j, n + j) = 1.0;
      P(2 * n + j, 2 * n + j) = 100.0;
    }
  }
};

// Eq. 3, literally (the one-step predictor form): x and S are the prediction for the next sample.
void eq3(const Stacked& m, VectorXd& x, MatrixXd& S, const VectorXd& y) {
  const MatrixXd K = m.A * S * m.C.transpose() * (m.C * S * m.C.transpose() + m.R).inverse();
  x = m.A * x + K * (y - m.C * x);
  S = (m.A * S - K * m.C * S) * m.A.transpose() + m.Q;
}

// Eqs. 4-5 on the stacked state: x = x - S D^T (D S D^T)^-1 (D x - d) over the violated bounds,
// growing the active set while the projection violates another bound.
int eq5(VectorXd& x, const MatrixXd& S, const VectorXd& lo, const VectorXd& hi) {
  const VectorXd x0 = x;
  std::vector<int> active(x.size(), 0);
  int n_active = 0;
  for (int i = 0; i < x.size(); ++i) {
    if (x0[i] < lo[i]) active[i] = -1, ++n_active;
    if (x0[i] > hi[i]) active[i] = 1, ++n_active;
  }
  if (n_active == 0) return 0;
  // The covariance is block diagonal per joint (no cross-joint terms), so each joint's constraints
  // only couple its own three states; the loop below still treats the stacked system as a whole.
  for (int iter = 0; iter < 3 * static_cast<int>(x.size()); ++iter) {
    std::vector<int> rows;
    for (int i = 0; i < x.size(); ++i) {
      if (active[i] != 0) rows.push_back(i);
    }
    MatrixXd D = MatrixXd::Zero(static_cast<int>(rows.size()), x.size());
    VectorXd d(static_cast<int>(rows.size()));
    for (size_t k = 0; k < rows.size(); ++k) {
      D(static_cast<int>(k), rows[k]) = 1.0;
      d[static_cast<int>(k)] = active[rows[k]] < 0 ? lo[rows[k]] : hi[rows[k]];
    }
    x = x0 - S * D.transpose() * (D * S * D.transpose()).inverse() * (D * x0 - d);
    bool grew = false;
    for (int i = 0; i < x.size(); ++i) {
      if (active[i] != 0) continue;
      if (x[i] < lo[i]) active[i] = -1, grew = true;
      if (x[i] > hi[i]) active[i] = 1, grew = true;
    }
    if (!grew) break;
  }
  return n_active;
}

TEST(KalmanTest, UnconstrainedFilterMatchesTheLiteralEq3OnRecordedMotion) {
  Recorded rec;
  const size_t n = rec.joints();
  const double dt = 1.0 / rec.traj.rate_hz;
  const double q = 1e5, r = 1e-4;
  const auto ys = prefiltered(rec, 3);
  ASSERT_GT(ys.size(), 600u) << "22.9 s at 30 Hz";

  KalmanParams kp;
  kp.measurement_var = r;
  kp.process_noise = q;
  kp.constrained = false;
  std::vector<MinJerkKalman> sut(n, MinJerkKalman(kp, KalmanBounds{}));
  for (size_t j = 0; j < n; ++j) sut[j].reset(ys[0][j]);

  const Stacked m(n, dt, q, r);
  VectorXd x;
  MatrixXd P;
  m.initial(ys[0], x, P);
  // eq. 3's state at step 0 is the prediction for step 1
  VectorXd xp = m.A * x;
  MatrixXd S = m.A * P * m.A.transpose() + m.Q;
  const Eigen::Matrix3d A1 = min_jerk_transition(dt);
  double worst = 0, worst_cov = 0;
  for (size_t k = 1; k < ys.size(); ++k) {
    eq3(m, xp, S, Eigen::Map<const VectorXd>(ys[k].data(), static_cast<int>(n)));
    for (size_t j = 0; j < n; ++j) {
      sut[j].step(ys[k][j], dt);
      // eq. 3's x_k = A x_{k|k}; its Sigma_k = A P_{k|k} A^T + Q
      const Eigen::Vector3d pred = A1 * sut[j].state();
      for (int s = 0; s < 3; ++s) {
        const double ref = xp[static_cast<int>(s * n + j)];
        worst = std::max(worst, std::fabs(pred[s] - ref) / std::max(1.0, std::fabs(ref)));
      }
      Eigen::Matrix3d Pp = A1 * sut[j].covariance() * A1.transpose();
      Pp(2, 2) += q * dt;
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
          const double ref = S(static_cast<int>(a * n + j), static_cast<int>(b * n + j));
          worst_cov =
              std::max(worst_cov, std::fabs(Pp(a, b) - ref) / std::max(1.0, std::fabs(ref)));
        }
      }
    }
  }
  std::printf(
      "[kalman] %zu samples x %zu joints: largest relative difference to eq. 3: state %.2e, "
      "covariance %.2e\n",
      ys.size(), n, worst, worst_cov);
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_cov, 1e-9);
}

TEST(KalmanTest, TheFilterInsideTheChainIsTheSameFilter) {
  // Through SafetyFilter::on_target (moving average N=3, dt from the source stamps).
  Recorded rec;
  SafetyFilterConfig cfg;
  cfg.kalman.constrained = false;
  cfg.jump.joint_enabled = false;
  cfg.jump.cartesian_enabled = false;
  auto sut = SafetyFilter::create(rec.profile, cfg);
  ASSERT_TRUE(sut) << sut.error().message;
  const auto ys = prefiltered(rec, 3);
  const size_t n = rec.joints();
  const double dt = 1.0 / rec.traj.rate_hz;
  const Stacked m(n, dt, cfg.kalman.process_noise,
                  cfg.kalman.measurement_noise_rad * cfg.kalman.measurement_noise_rad);
  VectorXd x;
  MatrixXd P;
  m.initial(ys[0], x, P);
  VectorXd xp = m.A * x;
  MatrixXd S = m.A * P * m.A.transpose() + m.Q;
  const Eigen::Matrix3d A1 = min_jerk_transition(dt);
  std::vector<double> zero;
  double worst = 0;
  const int64_t t0 = 1'700'000'000'000'000'000;
  for (size_t k = 0; k < rec.traj.samples.size(); ++k) {
    const int64_t stamp =
        t0 + static_cast<int64_t>(std::llround(static_cast<double>(k) * dt * 1e9));
    const auto v =
        (*sut)->on_target({"nao_v5", rec.traj.names, rec.traj.samples[k], zero, 1.0, 1, stamp},
                          1'000'000'000 + stamp - t0);
    ASSERT_EQ(v, Verdict::accepted) << k;
    if (k == 0) continue;
    eq3(m, xp, S, Eigen::Map<const VectorXd>(ys[k].data(), static_cast<int>(n)));
    for (size_t j = 0; j < n; ++j) {
      const auto idx = *rec.profile.index(rec.traj.names[j]);
      const Eigen::Vector3d pred = A1 * (*sut)->kalman(idx).state();
      for (int s = 0; s < 3; ++s) {
        const double ref = xp[static_cast<int>(s * n + j)];
        worst = std::max(worst, std::fabs(pred[s] - ref) / std::max(1.0, std::fabs(ref)));
      }
    }
  }
  EXPECT_LT(worst, 1e-6) << "dt from nanosecond stamps differs from 1/30 s by rounding only";
}

TEST(KalmanTest, ConstrainedFilterKeepsTheBoundsAndMatchesEq5OnRecordedMotion) {
  // Bounds well inside the motion (a third of the NAO's velocity and acceleration limits, the
  // position range shrunk by 0.3 rad) so the projection is active often.
  Recorded rec;
  const size_t n = rec.joints();
  const double dt = 1.0 / rec.traj.rate_hz;
  const double q = 1e5, r = 1e-4;
  const auto ys = prefiltered(rec, 3);
  KalmanParams kp;
  kp.measurement_var = r;
  kp.process_noise = q;
  kp.constrained = true;
  std::vector<MinJerkKalman> sut;
  VectorXd lo(3 * n), hi(3 * n);
  for (size_t j = 0; j < n; ++j) {
    const auto& ji = rec.info(j);
    KalmanBounds b;
    b.lo = Eigen::Vector3d(ji.lower_rad + 0.3, -ji.velocity_radps / 3, -ji.acceleration_radps2 / 3);
    b.hi = Eigen::Vector3d(ji.upper_rad - 0.3, ji.velocity_radps / 3, ji.acceleration_radps2 / 3);
    for (int s = 0; s < 3; ++s) {
      lo[static_cast<int>(s * n + j)] = b.lo[s];
      hi[static_cast<int>(s * n + j)] = b.hi[s];
    }
    sut.emplace_back(kp, b);
    sut.back().reset(ys[0][j]);
  }
  // Reference: textbook predict/update on the stacked state, then eq. 5 on the a-posteriori
  // estimate.
  const Stacked m(n, dt, q, r);
  VectorXd x;
  MatrixXd P;
  m.initial(ys[0], x, P);
  eq5(x, P, lo, hi);
  size_t projected = 0, violations = 0;
  double worst = 0;
  for (size_t k = 1; k < ys.size(); ++k) {
    x = m.A * x;
    P = m.A * P * m.A.transpose() + m.Q;
    const MatrixXd K = P * m.C.transpose() * (m.C * P * m.C.transpose() + m.R).inverse();
    x = x + K * (Eigen::Map<const VectorXd>(ys[k].data(), static_cast<int>(n)) - m.C * x);
    P = (MatrixXd::Identity(3 * n, 3 * n) - K * m.C) * P;
    P = 0.5 * (P + P.transpose()).eval();
    eq5(x, P, lo, hi);
    for (size_t j = 0; j < n; ++j) {
      if (sut[j].step(ys[k][j], dt)) ++projected;
      const auto& s = sut[j].state();
      for (int c = 0; c < 3; ++c) {
        const int i = static_cast<int>(c * n + j);
        if (s[c] < lo[i] - 1e-12 || s[c] > hi[i] + 1e-12 || !std::isfinite(s[c])) ++violations;
        worst = std::max(worst, std::fabs(s[c] - x[i]) / std::max(1.0, std::fabs(x[i])));
      }
    }
  }
  std::printf(
      "[kalman] constrained: projection active in %zu of %zu joint updates; bound violations %zu; "
      "largest relative difference to the stacked eq. 5 reference %.2e\n",
      projected, (ys.size() - 1) * n, violations, worst);
  EXPECT_GT(projected, 50u) << "the bounds must actually be exercised";
  EXPECT_EQ(violations, 0u);
  EXPECT_LT(worst, 1e-6);
}

TEST(KalmanTest, ProjectionOntoTheBoxIsTheCovarianceWeightedClosestPoint) {
  // A single bound: the closed form of eq. 5 equals the minimiser of (x-x0)^T P^-1 (x-x0) with
  // x[1] = hi[1], found here by brute force on the free coordinates.
  Eigen::Matrix3d P;
  P << 2.0, 0.6, 0.1, 0.6, 1.0, 0.3, 0.1, 0.3, 0.5;
  const Eigen::Vector3d x0(0.2, 3.0, 0.1), lo(-10, -1, -10), hi(10, 1, 10);
  Eigen::Vector3d x = x0;
  ASSERT_EQ(project_onto_box(x, P, lo, hi), 1);
  EXPECT_DOUBLE_EQ(x[1], 1.0);
  const Eigen::Matrix3d W = P.inverse();
  auto cost = [&](const Eigen::Vector3d& z) { return (z - x0).dot(W * (z - x0)); };
  const double c = cost(x);
  for (double a = -0.5; a <= 0.5; a += 0.01) {
    for (double b = -0.5; b <= 0.5; b += 0.01) {
      EXPECT_GE(cost(Eigen::Vector3d(x[0] + a, 1.0, x[2] + b)), c - 1e-12);
    }
  }
}

// ---- lag ----

// Lag of b behind a (seconds) from the peak of their cross-correlation, refined by a parabola.
double lag_s(const std::vector<double>& a, const std::vector<double>& b, double rate_hz,
             int max_lag = 30) {
  const size_t n = std::min(a.size(), b.size());
  const double ma =
      std::accumulate(a.begin(), a.begin() + static_cast<long>(n), 0.0) / static_cast<double>(n);
  const double mb =
      std::accumulate(b.begin(), b.begin() + static_cast<long>(n), 0.0) / static_cast<double>(n);
  std::vector<double> c(2 * static_cast<size_t>(max_lag) + 1, 0.0);
  for (int L = -max_lag; L <= max_lag; ++L) {
    double s = 0;
    for (size_t t = static_cast<size_t>(max_lag); t + static_cast<size_t>(max_lag) < n; ++t) {
      s += (a[t] - ma) * (b[static_cast<size_t>(static_cast<long>(t) + L)] - mb);
    }
    c[static_cast<size_t>(L + max_lag)] = s;
  }
  const size_t k = static_cast<size_t>(std::max_element(c.begin(), c.end()) - c.begin());
  double frac = 0;
  if (k > 0 && k + 1 < c.size()) {
    const double d = c[k - 1] - 2 * c[k] + c[k + 1];
    if (d < 0) frac = 0.5 * (c[k - 1] - c[k + 1]) / d;
  }
  return (static_cast<double>(k) - max_lag + frac) / rate_hz;
}

TEST(KalmanTest, ReportsTheLagTheKalmanFilterAddsToTheMovingAverage) {
  Recorded rec;
  const size_t n = rec.joints();
  const double dt = 1.0 / rec.traj.rate_hz;
  SafetyFilterConfig defaults;
  const int window = moving_average_window(defaults.moving_average.cutoff_hz,
                                           defaults.moving_average.input_rate_hz);
  const auto ys = prefiltered(rec, window);
  KalmanParams kp;
  kp.measurement_var =
      defaults.kalman.measurement_noise_rad * defaults.kalman.measurement_noise_rad;
  kp.process_noise = defaults.kalman.process_noise;
  std::vector<MinJerkKalman> kf;
  for (size_t j = 0; j < n; ++j) {
    const auto& ji = rec.info(j);
    KalmanBounds b;
    b.lo = Eigen::Vector3d(ji.lower_rad, -ji.velocity_radps, -ji.acceleration_radps2);
    b.hi = Eigen::Vector3d(ji.upper_rad, ji.velocity_radps, ji.acceleration_radps2);
    kf.emplace_back(kp, b);
  }
  std::vector<std::vector<double>> filt(n), pred(n), ma(n), raw(n);
  for (size_t k = 0; k < ys.size(); ++k) {
    for (size_t j = 0; j < n; ++j) {
      if (k == 0)
        kf[j].reset(ys[k][j]);
      else
        kf[j].step(ys[k][j], dt);
      raw[j].push_back(rec.traj.samples[k][j]);
      ma[j].push_back(ys[k][j]);
      filt[j].push_back(kf[j].state()[0]);
      pred[j].push_back(kf[j].predicted(dt)[0]);  // eq. 3's output: the estimate one sample ahead
    }
  }
  // The whole chain (moving average, Kalman, hard limits, 100 Hz commands) sampled at the targets,
  // driving a robot that executes every command.
  SafetyFilterConfig cfg;
  cfg.jump.joint_enabled = false;
  cfg.jump.cartesian_enabled = false;
  cfg.ramp.enabled = false;
  cfg.watchdog.startup_hold_s = 0;
  auto chain = SafetyFilter::create(rec.profile, cfg);
  ASSERT_TRUE(chain);
  std::vector<double> robot = rec.profile.posture("").value();
  std::vector<std::vector<double>> cmd(n);
  const std::vector<std::string> names = rec.profile.joint_names();
  std::vector<double> zero(names.size(), 0.0), none;
  int64_t now = 1'000'000'000;
  (*chain)->on_joint_state({"nao_v5", names, robot, zero}, now);
  // the operator enables motion (every safety filter starts disabled)
  ASSERT_EQ((*chain)->on_estop(EStopEvent{false, false, true, "operator", "", 1}, now),
            EStopLatch::Change::enabled);
  const int64_t period = 10'000'000;
  int64_t next_tick = now;
  const int64_t target_period = static_cast<int64_t>(std::llround(dt * 1e9));
  // No overshoot on the recording's reversals either (docs/safety.md): every command of a recorded
  // joint stays within the range of its recent targets + goal_overshoot_rad (the property test's
  // oracle, on real motion through the whole chain, Kalman filter included).
  std::vector<size_t> recorded;
  for (const auto& jn : rec.traj.names) recorded.push_back(*rec.profile.index(jn));
  test::OvershootOracle oracle(recorded, 2 * cfg.limits.goal_window_s,
                               cfg.limits.goal_overshoot_rad);
  std::vector<double> goal = robot;
  double worst_overshoot = 0;
  auto check = [&](const Command& c, int64_t t) {
    const bool following = (*chain)->mode() == Mode::following && !(*chain)->ramping(t);
    worst_overshoot =
        std::max(worst_overshoot, oracle.command(c, following, (*chain)->limits(), t));
  };
  for (size_t k = 0; k < rec.traj.samples.size(); ++k) {
    const int64_t t_target = 1'000'000'000 + static_cast<int64_t>(k) * target_period;
    while (next_tick < t_target) {  // 100 Hz ticks between targets; the robot follows at each
      if (const Command* c = (*chain)->command(next_tick)) {
        robot = c->positions;
        check(*c, next_tick);
      }
      (*chain)->on_joint_state({"nao_v5", names, robot, zero}, next_tick);
      next_tick += period;
    }
    for (size_t j = 0; j < n; ++j) goal[recorded[j]] = rec.traj.samples[k][j];
    oracle.target(t_target, goal, (*chain)->limits());
    (*chain)->on_target({"nao_v5", rec.traj.names, rec.traj.samples[k], none, 1.0, 1, 0}, t_target);
    const Command* c = (*chain)->command(t_target);
    ASSERT_NE(c, nullptr);
    check(*c, t_target);
    robot = c->positions;
    for (size_t j = 0; j < n; ++j)
      cmd[j].push_back(c->positions[*rec.profile.index(rec.traj.names[j])]);
  }
  std::printf("[lag] the chain's interventions over the recording:");
  for (size_t i = 0; i < kKindCount; ++i) {
    if ((*chain)->counters()[i] != 0) {
      std::printf(" %s=%llu", kind_name(static_cast<Kind>(i)),
                  static_cast<unsigned long long>((*chain)->counters()[i]));
    }
  }
  std::printf(" (of %zu targets)\n", rec.traj.samples.size());
  std::printf(
      "[overshoot] CMU 01_01 through the chain: %zu joint-commands checked; largest excess beyond "
      "the recent "
      "targets' range + %.3f rad: %.2e rad\n",
      oracle.checked(), cfg.limits.goal_overshoot_rad, worst_overshoot);
  EXPECT_LE(worst_overshoot, 1e-9) << oracle.first_failure();
  EXPECT_GT(oracle.checked(), 10000u);
  const size_t skip =
      30;  // the first second: filters settle (and the chain starts from the posture)
  auto tail = [&](const std::vector<double>& v) {
    return std::vector<double>(v.begin() + skip, v.end());
  };
  double sum_ma = 0, sum_kf = 0, sum_pred = 0, sum_cmd = 0;
  std::printf(
      "[lag] CMU 01_01 at %.0f Hz, moving average N=%d, Kalman q=%g r=(%.3g rad)^2; lag behind the "
      "raw "
      "target, ms (cross-correlation peak)\n",
      rec.traj.rate_hz, window, kp.process_noise, defaults.kalman.measurement_noise_rad);
  std::printf("[lag] %-15s %8s %8s %8s %8s %8s\n", "joint", "MA", "MA+KF", "KF adds", "eq.3 out",
              "commands");
  for (size_t j = 0; j < n; ++j) {
    const double l_ma = lag_s(tail(raw[j]), tail(ma[j]), rec.traj.rate_hz);
    const double l_kf = lag_s(tail(raw[j]), tail(filt[j]), rec.traj.rate_hz);
    const double l_pred = lag_s(tail(raw[j]), tail(pred[j]), rec.traj.rate_hz);
    const double l_cmd = lag_s(tail(raw[j]), tail(cmd[j]), rec.traj.rate_hz);
    sum_ma += l_ma, sum_kf += l_kf, sum_pred += l_pred, sum_cmd += l_cmd;
    std::printf("[lag] %-15s %8.1f %8.1f %8.1f %8.1f %8.1f\n", rec.traj.names[j].c_str(),
                l_ma * 1e3, l_kf * 1e3, (l_kf - l_ma) * 1e3, l_pred * 1e3, l_cmd * 1e3);
  }
  const double N = static_cast<double>(n);
  std::printf("[lag] %-15s %8.1f %8.1f %8.1f %8.1f %8.1f\n", "mean", sum_ma / N * 1e3,
              sum_kf / N * 1e3, (sum_kf - sum_ma) / N * 1e3, sum_pred / N * 1e3, sum_cmd / N * 1e3);
  // The tuning trade-off, on the recording plus white noise of 0.01 rad (a camera-based tracker's
  // jitter): lag the Kalman filter adds, and the RMS error to the clean recording, MA alone vs
  // MA+KF.
  std::mt19937_64 rng(4);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<std::vector<double>> noisy = rec.traj.samples;
  for (auto& s : noisy) {
    for (auto& v : s) v += noise(rng);
  }
  MovingAverage ma_n(n, window);
  std::vector<std::vector<double>> ma_noisy(n);
  for (const auto& s : noisy) {
    for (size_t j = 0; j < n; ++j) ma_noisy[j].push_back(ma_n.push(j, s[j]));
  }
  auto rms = [&](const std::vector<double>& a, const std::vector<double>& b) {
    double e = 0;
    for (size_t k = skip; k < a.size(); ++k) e += (a[k] - b[k]) * (a[k] - b[k]);
    return std::sqrt(e / static_cast<double>(a.size() - skip));
  };
  double ma_err = 0;
  for (size_t j = 0; j < n; ++j) ma_err += rms(ma_noisy[j], raw[j]);
  std::printf(
      "[lag] tuning, recording + 0.01 rad noise: moving average alone: RMS error %.4f rad\n",
      ma_err / N);
  std::printf("[lag] %10s %14s %16s\n", "q", "KF adds (ms)", "RMS error (rad)");
  for (double qq : {1e1, 1e2, 1e3, 1e4, 1e5, 1e6}) {
    KalmanParams kq = kp;
    kq.process_noise = qq;
    double lag_sum = 0, err_sum = 0;
    for (size_t j = 0; j < n; ++j) {
      MinJerkKalman f(kq, KalmanBounds{});
      std::vector<double> out;
      for (size_t k = 0; k < ys.size(); ++k) {
        if (k == 0)
          f.reset(ma_noisy[j][k]);
        else
          f.step(ma_noisy[j][k], dt);
        out.push_back(f.state()[0]);
      }
      lag_sum += lag_s(tail(raw[j]), tail(out), rec.traj.rate_hz) -
                 lag_s(tail(raw[j]), tail(ma_noisy[j]), rec.traj.rate_hz);
      err_sum += rms(out, raw[j]);
    }
    std::printf("[lag] %10g %14.1f %16.4f%s\n", qq, lag_sum / N * 1e3, err_sum / N,
                qq == kp.process_noise ? "   <- default" : "");
  }
  RecordProperty("lag_moving_average_ms", std::to_string(sum_ma / N * 1e3));
  RecordProperty("lag_kalman_added_ms", std::to_string((sum_kf - sum_ma) / N * 1e3));
  RecordProperty("lag_chain_ms", std::to_string(sum_cmd / N * 1e3));
  // The moving average delays by (N-1)/2 samples (seed 004: ~1 sample at 30 Hz).
  EXPECT_NEAR(sum_ma / N, (window - 1) / 2.0 * dt, 0.5 * dt);
  // Regression guard on the tuning, not a timing assertion: the Kalman filter adds under 2 samples.
  EXPECT_LT((sum_kf - sum_ma) / N, 2 * dt);
  // The commands follow the recording (the chain moved: a lag within a few samples, not the
  // cross-correlation's search bound of a chain that held still)
  EXPECT_GT(sum_cmd / N, 0.0);
  EXPECT_LT(sum_cmd / N, 6 * dt);
}

}  // namespace
}  // namespace mimic::safety_filter
