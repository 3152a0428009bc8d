#include "mimic/safety_filter/jump.hpp"

namespace mimic::safety_filter {

TipKinematics::TipKinematics(const robot_model::RobotProfile& profile,
                             const std::vector<std::string>& chains) {
  for (const auto& n : chains) {
    const robot_model::ChainInfo* c = profile.chain(n);
    if (c == nullptr) {
      missing_.push_back(n);
      continue;
    }
    Chain ch;
    ch.name = n;
    ch.joints = c->joints;
    ch.kdl = std::make_unique<KDL::Chain>(c->kdl);
    ch.fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(*ch.kdl);
    ch.q = KDL::JntArray(ch.kdl->getNrOfJoints());
    chains_.push_back(std::move(ch));
  }
}

bool TipKinematics::tips(const std::vector<double>& q, std::vector<Eigen::Vector3d>& out) {
  out.resize(chains_.size());
  for (size_t i = 0; i < chains_.size(); ++i) {
    Chain& c = chains_[i];
    for (size_t j = 0; j < c.joints.size(); ++j) c.q(static_cast<unsigned>(j)) = q[c.joints[j]];
    KDL::Frame f;
    if (c.fk->JntToCart(c.q, f) < 0) return false;
    out[i] = Eigen::Vector3d(f.p.x(), f.p.y(), f.p.z());
  }
  return true;
}

}  // namespace mimic::safety_filter
