#include "mimic/pose_estimator/person_selector.hpp"

#include <limits>

namespace mimic::pose_estimator {

Selection PersonSelector::acquire(const std::vector<PersonCandidate>& c) {
  Selection s;
  // a larger key is better
  auto key = [&](const PersonCandidate& p) {
    switch (cfg_.acquire) {
      case AcquirePolicy::nearest: return p.anchor_m ? -p.anchor_m->norm() : -1e9 + p.score;
      case AcquirePolicy::central: return -(p.centroid_px - cfg_.image_centre_px).norm();
      case AcquirePolicy::confidence: break;
    }
    return p.score;
  };
  std::optional<size_t> best;
  for (size_t i = 0; i < c.size(); ++i) {
    if (!best || key(c[i]) > key(c[*best])) best = i;
  }
  if (!best) {
    track_.reset();
    s.person_id = id_;
    return s;
  }
  ++id_;
  ++acquisitions_;
  track_ = Track{c[*best].anchor_m, c[*best].centroid_px};
  lost_ = 0;
  s.index = best;
  s.person_id = id_;
  s.acquired = true;
  return s;
}

Selection PersonSelector::select(const std::vector<PersonCandidate>& c) {
  if (!track_) return acquire(c);
  std::optional<size_t> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < c.size(); ++i) {
    double d;
    if (track_->anchor_m && c[i].anchor_m) {
      d = (*track_->anchor_m - *c[i].anchor_m).norm() / cfg_.gate_m;
    } else {
      d = (track_->centroid_px - c[i].centroid_px).norm() / cfg_.gate_px;
    }
    if (d <= 1.0 && d < best_d) {
      best_d = d;
      best = i;
    }
  }
  Selection s;
  if (best) {
    if (c[*best].anchor_m) track_->anchor_m = c[*best].anchor_m;
    track_->centroid_px = c[*best].centroid_px;
    lost_ = 0;
    s.index = best;
    s.person_id = id_;
    return s;
  }
  if (++lost_ > cfg_.lost_frames) return acquire(c);
  s.person_id = id_;
  return s;
}

}  // namespace mimic::pose_estimator
