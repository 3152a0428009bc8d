#pragma once
// Adaptation of the stereo stream to the loss its viewers report (docs/video.md). The viewer
// publishes cumulative counters frames_received and frames_lost (sequence gaps) in its Health;
// the controller turns each viewer's reports into the loss fraction over at least min_frames
// frames and walks a
// ladder of settings: first the JPEG quality goes down, then the image size, then the frame rate
// (every 2nd, 3rd ... input frame). Loss above loss_high steps one rung down (at most once per
// hold_s, so the effect of a step is seen before the next); loss below loss_low for recover_s
// steps one rung back up. A step down that did not lower the loss (the first decision after it
// still sees loss above loss_high and no lower than before the step: random link loss, not
// size-dependent loss) is undone, and that rung is not tried again for retry_s. Pure logic, no DDS,
// no clock of its own (times are passed in).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace mimic::video {

struct AdaptiveOptions {
  bool enabled = true;
  double loss_high = 0.10;
  double loss_low = 0.03;
  double recover_s = 5.0;
  double hold_s = 1.5;
  int min_quality = 40;
  int quality_step = 10;
  double min_scale = 0.5;
  double scale_step = 0.75;  // each size rung multiplies the eye size by this
  int max_rate_divisor = 3;  // the lowest rate: every 3rd input frame
  int min_frames = 90;  // decide on at least this many frames (~3 s at 30 fps): 5 % random loss
                        // exceeds 10 % in a 90-frame window about 1 % of the time
  double viewer_timeout_s = 5.0;  // a viewer not heard from for this long no longer counts
  double retry_s = 30.0;          // a step down that did not help is not retried for this long
};

struct StreamSetting {
  int quality = 80;
  double scale = 1.0;    // multiplies the configured eye size
  int rate_divisor = 1;  // publish every n-th input frame
  bool operator==(const StreamSetting&) const = default;
};

class AdaptiveController {
 public:
  AdaptiveController(const AdaptiveOptions& o, int base_quality);

  // One viewer's cumulative counters (key: its instance and pid), at monotonic time now_ns.
  void on_report(const std::string& viewer, uint64_t received, uint64_t lost, int64_t now_ns);
  // Drops viewers that have not reported for viewer_timeout_s.
  void expire(int64_t now_ns);

  const StreamSetting& current() const { return ladder_[static_cast<size_t>(level_)]; }
  int level() const { return level_; }
  int levels() const { return static_cast<int>(ladder_.size()); }
  double last_loss() const { return last_loss_; }  // worst viewer's loss in its last report
  uint64_t steps_down() const { return steps_down_; }
  uint64_t steps_up() const { return steps_up_; }
  uint64_t steps_undone() const { return steps_undone_; }
  const std::vector<StreamSetting>& ladder() const { return ladder_; }

 private:
  struct Viewer {
    uint64_t received = 0, lost = 0;
    int64_t last_ns = 0;
    double loss = 0;
  };
  void decide(int64_t now_ns);
  AdaptiveOptions o_;
  std::vector<StreamSetting> ladder_;
  std::map<std::string, Viewer> viewers_;
  int level_ = 0;
  double last_loss_ = 0;
  int64_t last_change_ns_ = 0;
  int64_t good_since_ns_ = -1;
  uint64_t steps_down_ = 0, steps_up_ = 0, steps_undone_ = 0;
  bool evaluating_ = false;      // a step down awaits its first decision
  double loss_before_step_ = 0;  // the loss that caused it
  int blocked_level_ = -1;       // rung not to be entered again before blocked_until_ns_
  int64_t blocked_until_ns_ = 0;
};

}  // namespace mimic::video
