#include "mimic/safety_filter/jump.hpp"

#include <spdlog/fmt/fmt.h>

#include <cmath>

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

JumpDetector::JumpDetector(const robot_model::RobotProfile& profile, const JumpConfig& cfg,
                           std::vector<double> thresholds)
    : cfg_(cfg), thr_(std::move(thresholds)) {
  const size_t n = profile.joint_names().size();
  names_ = profile.joint_names();
  if (cfg.cartesian_enabled) tips_ = TipKinematics(profile, cfg.chains);
  ref_q_.assign(n, 0.0);
  ref_valid_.assign(n, 0);
  acc_q_.assign(n, 0.0);
  acc_valid_.assign(n, 0);
  ref_full_.assign(n, 0.0);
  scratch_full_.assign(n, 0.0);
  ref_tips_.reserve(tips_.size());
  acc_tips_.reserve(tips_.size());
  new_tips_.reserve(tips_.size());
}

void JumpDetector::restart(const std::vector<double>& where) {
  std::fill(ref_valid_.begin(), ref_valid_.end(), 0);
  std::fill(acc_valid_.begin(), acc_valid_.end(), 0);
  ref_tips_valid_ = acc_tips_valid_ = false;
  step_frames_ = 0;
  step_hold_ = false;
  std::copy(where.begin(), where.end(), ref_full_.begin());
}

JumpResult JumpDetector::check(const std::vector<size_t>& idx,
                               const std::vector<double>& positions) {
  JumpResult r;
  bool consistent = true;  // within the thresholds of the previous well-formed target
  const size_t m = idx.size();
  for (size_t k = 0; k < m; ++k) {
    const size_t i = idx[k];
    const double q = positions[k];
    if (cfg_.joint_enabled) {
      if (acc_valid_[i] && r.verdict == Verdict::accepted && std::fabs(q - acc_q_[i]) > thr_[i]) {
        r.verdict = Verdict::joint_jump;
        r.why = fmt::format("jump of {:.3f} rad on {} (threshold {:.3f})", q - acc_q_[i], names_[i],
                            thr_[i]);
      }
      if (ref_valid_[i] && std::fabs(q - ref_q_[i]) > thr_[i]) consistent = false;
    }
    ref_q_[i] = q;
    ref_valid_[i] = 1;
  }
  // Cartesian jump of the chain tips
  have_tips_ = false;
  if (tips_.size() > 0) {
    scratch_full_ = ref_full_;
    for (size_t k = 0; k < m; ++k) scratch_full_[idx[k]] = positions[k];
    if (tips_.tips(scratch_full_, new_tips_)) {
      have_tips_ = true;
      for (size_t c = 0; c < new_tips_.size(); ++c) {
        if (acc_tips_valid_ && r.verdict == Verdict::accepted) {
          const double d = (new_tips_[c] - acc_tips_[c]).norm();
          if (d > cfg_.cartesian_threshold_m) {
            r.verdict = Verdict::cartesian_jump;
            r.why = fmt::format("{} tip moved {:.3f} m (threshold {:.3f})", tips_.name(c), d,
                                cfg_.cartesian_threshold_m);
          }
        }
        if (ref_tips_valid_ && (new_tips_[c] - ref_tips_[c]).norm() > cfg_.cartesian_threshold_m) {
          consistent = false;
        }
      }
      ref_tips_.swap(new_tips_);
      ref_tips_valid_ = true;
    }
    ref_full_.swap(scratch_full_);
  }
  if (r.verdict == Verdict::accepted) return r;
  step_frames_ = (step_frames_ > 0 && consistent) ? step_frames_ + 1 : 1;
  if (step_frames_ >= 2) {
    step_hold_ = true;  // a step that persists: hold
    if (step_frames_ > cfg_.settle_frames) r.settled = true;
  }
  if (!r.settled && step_hold_) {
    r.why = fmt::format("{}; holding until the new level has lasted {} targets", r.why,
                        cfg_.settle_frames);
  }
  return r;
}

void JumpDetector::accept(const std::vector<size_t>& idx, const std::vector<double>& positions) {
  step_frames_ = 0;
  step_hold_ = false;
  for (size_t k = 0; k < idx.size(); ++k) {
    acc_q_[idx[k]] = positions[k];
    acc_valid_[idx[k]] = 1;
  }
  if (have_tips_) {
    acc_tips_ = ref_tips_;
    acc_tips_valid_ = true;
  }
}

}  // namespace mimic::safety_filter
