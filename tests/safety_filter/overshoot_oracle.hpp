#pragma once
// The no-overshoot oracle (docs/safety.md, "No overshoot on reversals"): while the filter follows
// (not ramping), once a command of a joint is inside the range of that joint's targets of the last
// `window_s` (widened by `tol`) and can stop inside it (v^2 / (2 a_max) to the edge ahead), no
// later command leaves it. A ramp or a mode change may hand over a command moving faster than that;
// it is checked again from the moment it can stop inside. Used by the property test over random
// reversing streams and by the reference test on the CMU recording.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "mimic/safety_filter/filter.hpp"

namespace mimic::test {

class OvershootOracle {
 public:
  // joints: profile indices checked; window_s: how far back the targets reach (the test uses twice
  // the filter's goal_window_s: a turning point stays in it long after the command came back)
  OvershootOracle(std::vector<size_t> joints, double window_s, double tol)
      : joints_(std::move(joints)),
        window_ns_(static_cast<int64_t>(window_s * 1e9)),
        tol_(tol),
        recent_(joints_.size()),
        inside_(joints_.size(), 0) {}

  // A target (full vector, profile order) at time t, clamped to the position limits.
  void target(int64_t t, const std::vector<double>& q,
              const std::vector<safety_filter::JointLimits>& lim) {
    for (size_t k = 0; k < joints_.size(); ++k) {
      const size_t i = joints_[k];
      recent_[k].emplace_back(t, std::clamp(q[i], lim[i].lower, lim[i].upper));
      while (recent_[k].size() > 1 && recent_[k].front().first < t - window_ns_)
        recent_[k].pop_front();
    }
  }

  // A command; following: the filter follows and does not ramp. Returns the excess of the worst
  // checked joint (0: within), and keeps the worst and a description of the first failure.
  double command(const safety_filter::Command& c, bool following,
                 const std::vector<safety_filter::JointLimits>& lim, int64_t now) {
    if (!following) {
      std::fill(inside_.begin(), inside_.end(), 0);
      return 0;
    }
    double worst_now = 0;
    for (size_t k = 0; k < joints_.size(); ++k) {
      if (recent_[k].empty()) continue;
      double lo = 1e300, hi = -1e300;
      for (const auto& [t, q] : recent_[k]) lo = std::min(lo, q), hi = std::max(hi, q);
      const size_t i = joints_[k];
      const double q = c.positions[i];
      const double excess = std::max({0.0, q - (hi + tol_), (lo - tol_) - q});
      if (inside_[k]) {
        ++checked_;
        worst_now = std::max(worst_now, excess);
        if (excess > worst_) worst_ = excess;
        if (excess > 1e-9 && first_failure_.empty()) {
          first_failure_ = "joint " + std::to_string(i) + " q " + std::to_string(q) + " range [" +
                           std::to_string(lo) + ", " + std::to_string(hi) + "] at " +
                           std::to_string(now);
        }
      }
      const double v = c.velocities[i], a = lim[i].a_max;
      const double room = v > 0 ? hi + tol_ - q : q - (lo - tol_);
      if (excess <= 1e-9 && v * v / (2 * a) <= room + 1e-9) inside_[k] = 1;
    }
    return worst_now;
  }

  double worst() const { return worst_; }      // largest excess beyond range + tol, rad
  size_t checked() const { return checked_; }  // joint-commands checked
  const std::string& first_failure() const { return first_failure_; }

 private:
  std::vector<size_t> joints_;
  int64_t window_ns_;
  double tol_;
  std::vector<std::deque<std::pair<int64_t, double>>> recent_;
  std::vector<char> inside_;
  double worst_ = 0;
  size_t checked_ = 0;
  std::string first_failure_;
};

}  // namespace mimic::test
