// pose_estimator node: operator/keypoints_2d + operator/depth, matched by source stamp ->
// operator/skeleton (one tracked person). DDS wiring only; the logic is in estimator.cpp.
#include "node.hpp"

#include "mimic/msg/all.hpp"

namespace mimic::pose_estimator {

void PoseEstimatorNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  estimator_ = std::make_unique<PoseEstimator>(estimator_config(cfg));  // throws ConfigError
  matcher_ = std::make_unique<StampMatcher<msg::Keypoints2D, msg::DepthImage>>(matcher_config(cfg));
  auto& p = ctx.participant();
  keypoints_in_ = p.reader<msg::Keypoints2D>(cfg.keypoints_topic, dds::Qos::sensor_stream());
  depth_in_ = p.reader<msg::DepthImage>(cfg.depth_topic, dds::Qos::video());
  skeleton_out_ = p.writer<msg::Skeleton>(cfg.skeleton_topic, dds::Qos::sensor_stream());
  wakeup_.attach(*keypoints_in_, *depth_in_);
  log().info(
      "pose_estimator: {} + {} -> {} ({} frame, depth sampler {} r={}, match tolerance {} ms)",
      keypoints_in_->topic(), depth_in_->topic(), skeleton_out_->topic(), cfg.output_frame,
      cfg.depth_sampler, cfg.depth_window_radius_px, cfg.match_tolerance_ms);
}

void PoseEstimatorNode::activate(Context&) {}

StepResult PoseEstimatorNode::step(Context& ctx) {
  wakeup_.wait_for(std::chrono::milliseconds(100));
  const int64_t now = mono_now_ns();
  // depth first: the keypoints of a frame usually come after its depth
  msg::DepthImage d;
  while (depth_in_->take_next(d)) matcher_->push_b(d.header().source_stamp_ns(), std::move(d), now);
  msg::Keypoints2D k;
  while (keypoints_in_->take_next(k))
    matcher_->push_a(k.header().source_stamp_ns(), std::move(k), now);
  while (auto pair = matcher_->pop(now)) {
    auto r = estimator_->estimate(pair->first, pair->second, skeleton_);
    if (!r) {
      ++bad_input_;
      ctx.set_status(msg::STATUS_DEGRADED, r.error().message);
      if (bad_log_.ready()) log().warn("pose_estimator: frame dropped: {}", r.error().message);
      continue;
    }
    skeleton_out_->write(skeleton_);
    ++published_;
    ctx.set_status(skeleton_.persons_in_view() > 0 ? msg::STATUS_OK : msg::STATUS_DEGRADED,
                   skeleton_.persons_in_view() > 0 ? "" : "nobody in view");
  }
  const auto& s = estimator_->stats();
  const auto& m = matcher_->counters();
  ctx.set_counter("frames_matched", m.matched);
  ctx.set_counter("keypoints_unmatched", m.dropped_a);
  ctx.set_counter("depth_unmatched", m.dropped_b);
  ctx.set_counter("skeletons_published", published_);
  ctx.set_counter("bad_input", bad_input_);
  ctx.set_counter("persons_in_view", s.persons_in_view);
  ctx.set_counter("track_acquisitions", s.acquisitions);
  ctx.set_counter("frames_without_person", s.no_person);
  ctx.set_counter("keypoints_low_confidence", s.low_confidence);
  ctx.set_counter("keypoints_no_depth", s.no_depth);
  ctx.set_counter("depth_holes_repaired", s.holes_repaired);
  ctx.set_counter("keypoints_depth_gated", s.depth_gated);
  ctx.set_counter("jumps_rejected", s.jumps_rejected);
  ctx.set_counter("palm_frames", s.hand_frames);
  ctx.set_counter("keypoints_gaps", keypoints_in_->gaps());
  ctx.set_counter("depth_gaps", depth_in_->gaps());
  return StepResult::running;
}

void PoseEstimatorNode::deactivate(Context&) {}

}  // namespace mimic::pose_estimator
