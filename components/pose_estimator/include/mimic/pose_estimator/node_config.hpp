#pragma once
// The pose_estimator node's configuration (config/pose_estimator.yaml = `--print-config`), and
// its translation into the pure-logic EstimatorConfig / MatcherConfig.
#include <string>

#include "mimic/core/config.hpp"
#include "mimic/pose_estimator/estimator.hpp"
#include "mimic/pose_estimator/geometry.hpp"
#include "mimic/pose_estimator/stamp_matcher.hpp"

namespace mimic::pose_estimator {

struct NodeConfig {
  std::string keypoints_topic = "operator/keypoints_2d";
  std::string depth_topic = "operator/depth";
  std::string skeleton_topic = "operator/skeleton";
  double match_tolerance_ms = 10;
  double match_wait_ms = 500;
  int depth_buffer_frames = 8;
  double min_confidence = 0.3;
  std::string depth_sampler = "cluster_median";
  double depth_band_m = 0.05;
  int depth_window_radius_px = 3;
  int hand_window_radius_px = 2;
  bool depth_window_always = true;
  int min_valid_pixels = 3;
  double min_depth_m = 0.2;
  double max_depth_m = 10.0;
  double joint_depth_offset_scale = 1.0;
  double body_depth_gate_m = 1.0;
  double hand_depth_gate_m = 0.15;
  double max_joint_speed_m_s = 8.0;
  int jump_reacquire_frames = 3;
  int min_person_keypoints = 4;
  double track_gate_m = 0.5;
  double track_gate_px = 80;
  int track_lost_frames = 15;
  std::string track_acquire = "confidence";
  std::string output_frame = "camera";
  std::string camera_frame_id = "camera";
  std::string operator_frame_id = "operator";
  CameraPoseConfig extrinsic;
  bool publish_hand_joints = false;

  template <class V>
  void visit(V& v) {
    using config::OneOf;
    using config::Range;
    v("keypoints_topic", keypoints_topic, "2D keypoints in (sensor_stream)");
    v("depth_topic", depth_topic, "depth frames in (video)");
    v("skeleton_topic", skeleton_topic, "3D skeleton out (sensor_stream)");
    v("match_tolerance_ms", match_tolerance_ms,
      "keypoints and depth pair when their source stamps differ by at most this", Range{0, 1000});
    v("match_wait_ms", match_wait_ms, "how long keypoints wait for their depth frame",
      Range{1, 10000});
    v("depth_buffer_frames", depth_buffer_frames, "depth frames kept for matching", Range{1, 64});
    v("min_confidence", min_confidence, "keypoints below this confidence are absent", Range{0, 1});
    v("depth_sampler", depth_sampler,
      "depth at a keypoint: cluster_median (median of the keypoint's surface in the window; "
      "repairs holes, keeps edges), "
      "median (plain window median), mean (seed 003), pixel (single pixel, holes absent)",
      OneOf{{"cluster_median", "median", "mean", "pixel"}});
    v("depth_band_m", depth_band_m,
      "cluster_median: depth band of one surface (>= 3 sigma of the sensor noise)",
      Range{0.001, 2});
    v("depth_window_radius_px", depth_window_radius_px, "window radius: (2r+1)^2 pixels",
      Range{0, SamplerConfig::kMaxRadius});
    v("hand_window_radius_px", hand_window_radius_px,
      "window radius for hand keypoints (fingers are a few pixels wide)",
      Range{0, SamplerConfig::kMaxRadius});
    v("depth_window_always", depth_window_always,
      "true: the window also denoises valid pixels; false: only repairs holes");
    v("min_valid_pixels", min_valid_pixels, "valid pixels a window estimate needs", Range{1, 441});
    v("min_depth_m", min_depth_m, "valid depth range, lower end", Range{0, 100});
    v("max_depth_m", max_depth_m, "valid depth range, upper end", Range{0, 100});
    v("joint_depth_offset_scale", joint_depth_offset_scale,
      "scale of the skin-to-joint-centre offsets (0: report the surface)", Range{0, 3});
    v("body_depth_gate_m", body_depth_gate_m,
      "body keypoints farther than this from the person's median depth are absent (0: off)",
      Range{0, 10});
    v("hand_depth_gate_m", hand_depth_gate_m,
      "hand keypoints farther than this from the hand's median depth are absent (0: off)",
      Range{0, 10});
    v("max_joint_speed_m_s", max_joint_speed_m_s,
      "faster joint moves are rejected as jumps (0: off)", Range{0, 100});
    v("jump_reacquire_frames", jump_reacquire_frames,
      "a jump is accepted after this many consecutive rejections", Range{1, 1000});
    v("min_person_keypoints", min_person_keypoints,
      "confident body keypoints a detection needs to count as a person", Range{1, 25});
    v("track_gate_m", track_gate_m, "3D gate of the tracked person between frames",
      Range{0.01, 10});
    v("track_gate_px", track_gate_px, "2D gate when depth is missing", Range{1, 10000});
    v("track_lost_frames", track_lost_frames,
      "frames without the tracked person before another is acquired", Range{0, 100000});
    v("track_acquire", track_acquire,
      "who is tracked at start / after a loss: confidence (most confident), nearest (to the "
      "camera), central (in the image)",
      OneOf{{"confidence", "nearest", "central"}});
    v("output_frame", output_frame, "camera: optical frame; operator: through the extrinsic",
      OneOf{{"camera", "operator"}});
    v("camera_frame_id", camera_frame_id, "header.frame_id of camera-frame output");
    v("operator_frame_id", operator_frame_id, "header.frame_id of operator-frame output");
    v.section("extrinsic", extrinsic,
              "camera pose in the operator frame (used when output_frame = operator)");
    v("publish_hand_joints", publish_hand_joints,
      "also publish the 42 hand joints (joint_set BODY_25_HANDS, ids 25-66)");
  }
};

// Throws config::ConfigError naming the key when the values do not make sense together.
inline EstimatorConfig estimator_config(const NodeConfig& c) {
  EstimatorConfig e;
  e.min_confidence = c.min_confidence;
  auto mode = parse_sampler_mode(c.depth_sampler);
  if (!mode) throw config::ConfigError("depth_sampler: " + mode.error().message);
  e.sampler.mode = *mode;
  e.sampler.radius_px = c.depth_window_radius_px;
  e.hand_radius_px = c.hand_window_radius_px;
  e.sampler.window_always = c.depth_window_always;
  e.sampler.min_valid_pixels = c.min_valid_pixels;
  e.sampler.band_m = c.depth_band_m;
  e.sampler.min_depth_m = c.min_depth_m;
  e.sampler.max_depth_m = c.max_depth_m;
  if (c.min_depth_m >= c.max_depth_m)
    throw config::ConfigError("min_depth_m: must be below max_depth_m");
  e.joint_depth_offset_scale = c.joint_depth_offset_scale;
  e.body_depth_gate_m = c.body_depth_gate_m;
  e.hand_depth_gate_m = c.hand_depth_gate_m;
  e.max_joint_speed_m_s = c.max_joint_speed_m_s;
  e.jump_reacquire_frames = c.jump_reacquire_frames;
  e.min_person_keypoints = c.min_person_keypoints;
  e.selector.gate_m = c.track_gate_m;
  e.selector.gate_px = c.track_gate_px;
  e.selector.lost_frames = c.track_lost_frames;
  e.selector.acquire = c.track_acquire == "nearest"   ? AcquirePolicy::nearest
                       : c.track_acquire == "central" ? AcquirePolicy::central
                                                      : AcquirePolicy::confidence;
  e.output_operator_frame = c.output_frame == "operator";
  auto pose = camera_pose(c.extrinsic);
  if (!pose) throw config::ConfigError("extrinsic." + pose.error().message);
  e.camera_in_operator = *pose;
  e.camera_frame_id = c.camera_frame_id;
  e.operator_frame_id = c.operator_frame_id;
  e.publish_hand_joints = c.publish_hand_joints;
  return e;
}

inline MatcherConfig matcher_config(const NodeConfig& c) {
  MatcherConfig m;
  m.tolerance_ns = seconds_to_ns(c.match_tolerance_ms * 1e-3);
  m.max_wait_ns = seconds_to_ns(c.match_wait_ms * 1e-3);
  m.max_b = static_cast<size_t>(c.depth_buffer_frames);
  m.max_a = 32;
  return m;
}

}  // namespace mimic::pose_estimator
