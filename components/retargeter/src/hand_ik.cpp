#include "mimic/retargeter/hand_ik.hpp"

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>

#include <cmath>
#include <stdexcept>

namespace mimic::retargeter {
namespace {
KDL::Frame to_kdl(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d r = t.linear();
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0),
                                  r(2, 1), r(2, 2)),
                    KDL::Vector(t.translation().x(), t.translation().y(), t.translation().z()));
}
Eigen::Isometry3d from_kdl(const KDL::Frame& f) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    t.translation()[i] = f.p[i];
    for (int j = 0; j < 3; ++j) t.linear()(i, j) = f.M(i, j);
  }
  return t;
}
}  // namespace

struct ChainIk::Impl {
  KDL::Chain chain;
  std::vector<size_t> joints;
  KDL::JntArray lower, upper;
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk;
  std::unique_ptr<KDL::ChainIkSolverVel_pinv> vel;
  std::unique_ptr<KDL::ChainIkSolverPos_NR_JL> nr;
  std::unique_ptr<KDL::ChainIkSolverPos_LMA> lma_pose, lma_position;
};

ChainIk::ChainIk(const robot_model::RobotProfile& profile, const std::string& name)
    : impl_(std::make_unique<Impl>()) {
  const auto* c = profile.chain(name);
  if (c == nullptr)
    throw std::invalid_argument("robot " + profile.id() + " has no chain '" + name + "'");
  impl_->chain = c->kdl;
  impl_->joints = c->joints;
  const unsigned n = impl_->chain.getNrOfJoints();
  impl_->lower.resize(n);
  impl_->upper.resize(n);
  for (unsigned i = 0; i < n; ++i) {
    impl_->lower(i) = profile.joints()[c->joints[i]].lower_rad;
    impl_->upper(i) = profile.joints()[c->joints[i]].upper_rad;
  }
  impl_->fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(impl_->chain);
  impl_->vel = std::make_unique<KDL::ChainIkSolverVel_pinv>(impl_->chain);
  impl_->nr = std::make_unique<KDL::ChainIkSolverPos_NR_JL>(
      impl_->chain, impl_->lower, impl_->upper, *impl_->fk, *impl_->vel, 200, 1e-5);
  Eigen::Matrix<double, 6, 1> pose_w, pos_w;
  pose_w << 1, 1, 1, 0.1, 0.1, 0.1;  // metres vs radians: 10 cm ~ 1 rad
  pos_w << 1, 1, 1, 0, 0, 0;
  impl_->lma_pose = std::make_unique<KDL::ChainIkSolverPos_LMA>(impl_->chain, pose_w, 1e-6, 300);
  impl_->lma_position = std::make_unique<KDL::ChainIkSolverPos_LMA>(impl_->chain, pos_w, 1e-6, 300);
}
ChainIk::~ChainIk() = default;
ChainIk::ChainIk(ChainIk&&) noexcept = default;

const std::vector<size_t>& ChainIk::joints() const { return impl_->joints; }
size_t ChainIk::size() const { return impl_->joints.size(); }

Eigen::Isometry3d ChainIk::forward(const std::vector<double>& q) const {
  KDL::JntArray j(impl_->chain.getNrOfJoints());
  for (unsigned i = 0; i < j.rows() && i < q.size(); ++i) j(i) = q[i];
  KDL::Frame f;
  impl_->fk->JntToCart(j, f);
  return from_kdl(f);
}

IkResult ChainIk::solve(const Eigen::Isometry3d& target, const std::vector<double>& q0,
                        bool use_orientation) const {
  const unsigned n = impl_->chain.getNrOfJoints();
  KDL::JntArray seed(n), out(n);
  for (unsigned i = 0; i < n; ++i) {
    const double v =
        i < q0.size() && std::isfinite(q0[i]) ? q0[i] : 0.5 * (impl_->lower(i) + impl_->upper(i));
    seed(i) = std::clamp(v, impl_->lower(i), impl_->upper(i));
  }
  const KDL::Frame goal = to_kdl(target);
  IkResult r;
  int rc = -1;
  if (use_orientation && n >= 6) {
    rc = impl_->nr->CartToJnt(seed, goal, out);
  } else {
    rc = (use_orientation ? impl_->lma_pose : impl_->lma_position)->CartToJnt(seed, goal, out);
  }
  r.q.resize(n);
  for (unsigned i = 0; i < n; ++i) {
    const double v = std::isfinite(out(i)) ? out(i) : seed(i);
    r.q[i] = std::clamp(v, impl_->lower(i), impl_->upper(i));
  }
  const Eigen::Isometry3d got = forward(r.q);
  r.position_error_m = (got.translation() - target.translation()).norm();
  r.orientation_error_rad = Eigen::AngleAxisd(got.linear().transpose() * target.linear()).angle();
  r.converged = rc >= 0;
  return r;
}

void HandFollower::start(const Eigen::Isometry3d& operator_hand,
                         const Eigen::Isometry3d& robot_hand) {
  op0_ = operator_hand;
  robot0_ = robot_hand;
  tracking_ = true;
}

Eigen::Isometry3d HandFollower::target(const Eigen::Isometry3d& operator_hand,
                                       double position_scale, bool orientation) const {
  Eigen::Isometry3d t = robot0_;
  t.translation() += position_scale * (operator_hand.translation() - op0_.translation());
  if (orientation)
    t.linear() = (operator_hand.linear() * op0_.linear().transpose()) * robot0_.linear();
  return t;
}

}  // namespace mimic::retargeter
