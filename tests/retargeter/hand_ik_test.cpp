// Cartesian hand targets solved by KDL on the URDF chains (seed 003 method 3).
#include <gtest/gtest.h>

#include <random>

#include "mimic/retargeter/hand_ik.hpp"

namespace mimic::retargeter {
namespace {

robot_model::RobotProfile profile(const std::string& id) {
  auto p = robot_model::RobotProfile::load_by_id(id);
  EXPECT_TRUE(p);
  return std::move(*p);
}

std::vector<double> random_q(const robot_model::RobotProfile& p, const ChainIk& ik,
                             std::mt19937& rng, double margin) {
  std::uniform_real_distribution<double> u(margin, 1.0 - margin);
  std::vector<double> q(ik.size());
  for (size_t k = 0; k < q.size(); ++k) {
    const auto& j = p.joints()[ik.joints()[k]];
    q[k] = j.lower_rad + u(rng) * j.range();
  }
  return q;
}

TEST(HandIkTest, BimanualReachesReachablePosesWithinLimits) {
  const auto p = profile("bimanual");
  for (const char* chain : {"left_arm", "right_arm"}) {
    ChainIk ik(p, chain);
    ASSERT_EQ(ik.size(), 6u);
    std::mt19937 rng(11);
    int converged = 0;
    for (int i = 0; i < 100; ++i) {
      const auto q_true = random_q(p, ik, rng, 0.1);
      const Eigen::Isometry3d goal = ik.forward(q_true);
      // seed near the answer, as tracking does (the previous solution)
      auto seed = q_true;
      for (auto& v : seed) v += 0.1;
      const IkResult r = ik.solve(goal, seed, true);
      for (size_t k = 0; k < r.q.size(); ++k) {
        const auto& j = p.joints()[ik.joints()[k]];
        ASSERT_GE(r.q[k], j.lower_rad);
        ASSERT_LE(r.q[k], j.upper_rad);
      }
      if (r.position_error_m < 1e-4 && r.orientation_error_rad < 1e-3) ++converged;
    }
    EXPECT_GE(converged, 95) << chain;
  }
}

TEST(HandIkTest, UnreachableTargetStaysWithinLimits) {
  const auto p = profile("bimanual");
  ChainIk ik(p, "left_arm");
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(5, 5, 5);
  const IkResult r = ik.solve(far, std::vector<double>(ik.size(), 0.0), true);
  EXPECT_GT(r.position_error_m, 1.0);
  for (size_t k = 0; k < r.q.size(); ++k) {
    const auto& j = p.joints()[ik.joints()[k]];
    EXPECT_GE(r.q[k], j.lower_rad);
    EXPECT_LE(r.q[k], j.upper_rad);
    EXPECT_TRUE(std::isfinite(r.q[k]));
  }
}

TEST(HandIkTest, NaoFiveJointArmSolvesPosition) {
  const auto p = profile("nao_v5");
  ChainIk ik(p, "left_arm");
  ASSERT_EQ(ik.size(), 5u);
  std::mt19937 rng(5);
  int ok = 0;
  for (int i = 0; i < 100; ++i) {
    const auto q_true = random_q(p, ik, rng, 0.1);
    auto seed = q_true;
    for (auto& v : seed) v -= 0.1;
    const IkResult r = ik.solve(ik.forward(q_true), seed, false);
    if (r.position_error_m < 1e-3) ++ok;
  }
  EXPECT_GE(ok, 90);
}

TEST(HandFollowerTest, MovesByTheOperatorsDisplacementSinceTrackingStarted) {
  HandFollower f;
  Eigen::Isometry3d op0 = Eigen::Isometry3d::Identity(), robot0 = Eigen::Isometry3d::Identity();
  op0.translation() = Eigen::Vector3d(0.3, 0.2, -0.1);
  robot0.translation() = Eigen::Vector3d(0.15, 0.1, 0.0);
  f.start(op0, robot0);
  Eigen::Isometry3d op = op0;
  op.translation() += Eigen::Vector3d(0.1, 0, 0.05);
  op.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Isometry3d t = f.target(op, 0.5, true);
  EXPECT_TRUE(t.translation().isApprox(Eigen::Vector3d(0.2, 0.1, 0.025), 1e-12));
  EXPECT_NEAR(Eigen::AngleAxisd(t.linear()).angle(), 0.3, 1e-12);
  EXPECT_TRUE(f.target(op, 0.5, false).linear().isApprox(Eigen::Matrix3d::Identity()));
}

}  // namespace
}  // namespace mimic::retargeter
