#include "mimic/video_splitter/adaptive.hpp"
#include "mimic/core/clock.hpp"

#include <algorithm>
#include <cmath>

namespace mimic::video {

AdaptiveController::AdaptiveController(const AdaptiveOptions& o, int base_quality) : o_(o) {
  StreamSetting s;
  s.quality = base_quality;
  ladder_.push_back(s);
  if (!o.enabled) return;
  // Quality first: cheapest for the eye, and JPEG size falls quickly with it.
  while (s.quality > o.min_quality && o.quality_step > 0) {
    s.quality = std::max(o.min_quality, s.quality - o.quality_step);
    ladder_.push_back(s);
  }
  // Then size: fewer bytes, fewer RTPS fragments per frame, fewer chances to lose one.
  while (s.scale > o.min_scale + 1e-9 && o.scale_step > 0 && o.scale_step < 1) {
    s.scale = std::max(o.min_scale, s.scale * o.scale_step);
    ladder_.push_back(s);
  }
  // Then rate.
  while (s.rate_divisor < o.max_rate_divisor) {
    ++s.rate_divisor;
    ladder_.push_back(s);
  }
}

void AdaptiveController::on_report(const std::string& viewer, uint64_t received, uint64_t lost,
                                   int64_t now_ns) {
  auto [it, fresh] = viewers_.try_emplace(viewer);
  Viewer& v = it->second;
  if (fresh || received < v.received ||
      lost < v.lost) {  // new viewer, or it restarted: new baseline
    v.received = received;
    v.lost = lost;
    v.last_ns = now_ns;
    v.loss = 0;
    return;
  }
  const uint64_t dr = received - v.received, dl = lost - v.lost;
  v.last_ns = now_ns;
  if (dr + dl < static_cast<uint64_t>(std::max(1, o_.min_frames)))
    return;  // wait for more evidence
  v.received = received;
  v.lost = lost;
  v.loss = static_cast<double>(dl) / static_cast<double>(dr + dl);
  decide(now_ns);
}

void AdaptiveController::expire(int64_t now_ns) {
  const auto timeout = seconds_to_ns(o_.viewer_timeout_s);
  for (auto it = viewers_.begin(); it != viewers_.end();) {
    if (now_ns - it->second.last_ns > timeout) {
      it = viewers_.erase(it);
    } else {
      ++it;
    }
  }
}

void AdaptiveController::decide(int64_t now_ns) {
  double worst = 0;
  for (const auto& [k, v] : viewers_) worst = std::max(worst, v.loss);
  last_loss_ = worst;
  if (!o_.enabled) return;
  const auto hold = seconds_to_ns(o_.hold_s);
  const bool may_change = steps_down_ + steps_up_ == 0 || now_ns - last_change_ns_ >= hold;
  if (evaluating_ && may_change) {
    evaluating_ = false;
    if (worst > o_.loss_high && worst >= loss_before_step_ * 0.95) {
      // The step did not lower the loss: undo it, and do not try that rung again for a while.
      blocked_level_ = level_;
      blocked_until_ns_ = now_ns + seconds_to_ns(o_.retry_s);
      --level_;
      ++steps_undone_;
      last_change_ns_ = now_ns;
      good_since_ns_ = -1;
      return;
    }
  }
  if (worst > o_.loss_high) {
    good_since_ns_ = -1;
    const bool blocked = now_ns < blocked_until_ns_ && level_ + 1 >= blocked_level_;
    if (may_change && level_ + 1 < levels() && !blocked) {
      loss_before_step_ = worst;
      evaluating_ = true;
      ++level_;
      ++steps_down_;
      last_change_ns_ = now_ns;
    }
  } else if (worst < o_.loss_low) {
    if (good_since_ns_ < 0) good_since_ns_ = now_ns;
    if (level_ > 0 && may_change && now_ns - good_since_ns_ >= seconds_to_ns(o_.recover_s)) {
      evaluating_ = false;
      --level_;
      ++steps_up_;
      last_change_ns_ = now_ns;
      good_since_ns_ = now_ns;
    }
  } else {
    good_since_ns_ = -1;
  }
}

}  // namespace mimic::video
