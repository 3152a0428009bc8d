#pragma once
// The virtual RGB-D camera: real human motion (a CMU BVH frame) seen by a configurable pinhole
// camera, giving what an RGB-D sensor + OpenPose would give (Keypoints2D, a 16UC1 DepthImage) and
// the ground truth the estimator is measured against.
//
// - Body: BODY_25 points of mimic::motion::body25_points; hands: 21 OpenPose points from a fixed
//   adult hand template (palm 9-10 cm, slight curl) attached to the BVH wrist joint frames.
// - Depth: the body rendered as capsules along the bones (trunk, limbs, fingers) and spheres
// (head),
//   over a floor (operator z = 0) and a wall at `background_m` along the optical axis; depth is
//   optical-axis z, quantised to depth_unit_m, 0 = invalid.
// - Noise (all optional, seeded): Kinect-like axial noise sigma(z) = a + b (z - 0.4 m)^2 (Nguyen,
//   Izadi, Lovell 2012, Kinect v1: a = 1.2 mm, b = 1.9 mm/m^2), random pixel dropouts, invalid
//   patches (zero discs anywhere and at keypoints), dropouts along depth discontinuities (the
//   shadow band of structured-light sensors), 2D keypoint noise.
// - Occlusion: a keypoint whose rendered depth is in front of its own surface (something else
//   covers it) is occluded: reported with occluded_confidence (0 = not detected, OpenPose's 0,0,0).
//   Keypoints outside the image are not detected.
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/pose_estimator/geometry.hpp"
#include "mimic/pose_estimator/hand_frame.hpp"

namespace mimic::motion {
class Bvh;
struct BvhPose;
}  // namespace mimic::motion

namespace mimic::pose_estimator {

// One person's 3D keypoints (operator frame unless said otherwise) and palm frames.
struct BodyKeypoints {
  std::array<Eigen::Vector3d, 25> body;
  HandPoints left_hand;
  HandPoints right_hand;
  Eigen::Matrix3d left_palm = Eigen::Matrix3d::Identity();  // palm_frame() of the true points
  Eigen::Matrix3d right_palm = Eigen::Matrix3d::Identity();
};

// The hand template: 21 points in hand coordinates (a: wrist -> fingers, t: towards the thumb,
// n: out of the palm), metres. The same coordinates serve both hands; the axes differ per hand.
const std::array<Eigen::Vector3d, 21>& hand_template();

// BODY_25 + both hands of a BVH frame in the operator frame. center_root removes the root's
// horizontal (x, y) position, keeping the performer in front of a fixed camera.
Expected<BodyKeypoints> body_keypoints(const motion::Bvh& bvh, const motion::BvhPose& pose,
                                       bool center_root);

// Moves every point of b by t (e.g. a bystander standing beside the operator).
BodyKeypoints transformed(const BodyKeypoints& b, const Eigen::Isometry3d& t);

struct VirtualCameraConfig {
  Intrinsics intrinsics;
  Eigen::Isometry3d camera_in_operator = Eigen::Isometry3d::Identity();
  double depth_unit_m = 0.001;
  double background_m = 4.5;  // wall distance along the optical axis (0: no wall)
  bool floor = true;          // the operator-frame plane z = 0
  double max_range_m = 8.0;   // farther: invalid (0)
  // noise
  double keypoint_noise_px = 0;  // 2D sigma
  bool depth_noise = false;
  double noise_a_m = 0.0012;
  double noise_b_per_m = 0.0019;
  double dropout_probability = 0;        // per pixel
  int hole_patches = 0;                  // zero discs at random places, per frame
  double keypoint_hole_probability = 0;  // per keypoint: a zero disc near it
  int hole_radius_px = 3;                // radius of those discs (1..radius)
  double edge_dropout_probability = 0;   // pixels next to a > edge_jump_m discontinuity
  double edge_jump_m = 0.08;
  // occlusion and confidence
  bool occlusion = true;
  double occlusion_margin_m = 0.02;
  float visible_confidence = 0.9f;
  float occluded_confidence = 0.0f;  // 0: occluded keypoints are "not detected" (0,0,0)
  uint64_t seed = 1;
};

struct VirtualFrame {
  msg::Keypoints2D keypoints;  // people in the order given; header.source_stamp_ns = stamp
  msg::DepthImage depth;
  BodyKeypoints truth_operator;  // the first person
  BodyKeypoints truth_camera;
  std::array<bool, 25> body_visible{};  // first person: detected with visible confidence
  std::array<bool, 21> left_hand_visible{};
  std::array<bool, 21> right_hand_visible{};
};

class VirtualCamera {
 public:
  explicit VirtualCamera(VirtualCameraConfig cfg);
  // Renders people (operator frame; the first is the one the truth describes) into out.
  void render(const std::vector<BodyKeypoints>& people, int64_t stamp_ns, VirtualFrame& out);
  const VirtualCameraConfig& config() const { return cfg_; }
  // The clean (noise-free, hole-free) depth of the last render, metres, row-major.
  const std::vector<float>& clean_depth_m() const { return clean_; }

 private:
  VirtualCameraConfig cfg_;
  Eigen::Isometry3d op_to_cam_;
  std::mt19937_64 rng_;
  std::vector<float> clean_;
  std::vector<float> zbuf_;
};

// The sensor message parts of a config (intrinsics into a msg::CameraIntrinsics).
msg::CameraIntrinsics to_msg(const Intrinsics& k);

}  // namespace mimic::pose_estimator
