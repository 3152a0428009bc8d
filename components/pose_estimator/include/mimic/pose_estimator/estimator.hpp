#pragma once
// 2D keypoints + a registered depth image -> the 3D skeleton of one tracked person (seed 003,
// improved). Pure logic: no DDS; the node (src/node.cpp) matches the inputs by stamp and publishes.
//
// Per keypoint (no point cloud is built):
//   1. confidence below min_confidence, or an OpenPose "not detected" (0,0,0): absent.
//   2. depth at the keypoint's pixel (scaled from the keypoint image to the depth image) by the
//      neighbourhood sampler (depth_sampler.hpp: by default the median of the window pixels on the
//      keypoint's own surface, which also repairs zero pixels; a smaller window for the hands);
//      no valid depth: absent.
//   3. deprojected with the intrinsics, then moved along the viewing ray by the keypoint's
//      surface-to-joint-centre offset (a camera sees the skin; a joint centre is inside the limb).
//   4. gates, each turning a keypoint absent rather than guessing: body depth gate (farther than
//      body_depth_gate_m from the person's median depth: the window hit the background or an
//      occluder), hand depth gate (same, around the hand's median), jump rejection (moved faster
//      than max_joint_speed_m_s since the last accepted position; seed 003 used 10 cm per frame;
//      accepted after jump_reacquire_frames consecutive rejections, so a joint is never stuck).
// Absent joints are published with present = false and a zero position: never as a guess.
// COCO-18 input is converted to BODY_25 (MidHip = mean of the 3D hips; feet absent).
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/pose_estimator/depth_sampler.hpp"
#include "mimic/pose_estimator/geometry.hpp"
#include "mimic/pose_estimator/hand_frame.hpp"
#include "mimic/pose_estimator/person_selector.hpp"

namespace mimic::msg {
class Keypoints2D;
class Skeleton;
class Person2D;
}  // namespace mimic::msg

namespace mimic::pose_estimator {

constexpr size_t kBody25 = 25;
constexpr size_t kHandPoints = 21;
constexpr uint32_t kLeftHandJointBase = 25;  // joint ids when hand joints are published
constexpr uint32_t kRightHandJointBase = 46;

// Surface-to-joint-centre offsets (m) along the viewing ray, adult anthropometry (limb radii).
extern const std::array<double, kBody25> kBody25SurfaceOffsetM;
extern const std::array<double, kHandPoints> kHandSurfaceOffsetM;

struct EstimatorConfig {
  double min_confidence = 0.3;  // below: absent
  SamplerConfig sampler;        // depth neighbourhood estimate
  int hand_radius_px = 2;       // window radius for hand keypoints (-1: sampler.radius_px)
  double joint_depth_offset_scale = 1.0;  // 0: report the visible surface point
  double body_depth_gate_m = 1.0;         // 0: off
  double hand_depth_gate_m = 0.15;        // 0: off
  double max_joint_speed_m_s = 8.0;       // 0: no jump rejection
  double jump_margin_m = 0.05;            // added to speed * dt
  double jump_memory_s = 0.5;             // older last positions are not used for gating
  int jump_reacquire_frames = 3;
  int min_person_keypoints = 4;  // confident body keypoints for a detection to be a person
  SelectorConfig selector;
  bool output_operator_frame = false;  // false: camera frame
  Eigen::Isometry3d camera_in_operator = Eigen::Isometry3d::Identity();
  std::string camera_frame_id = "camera";
  std::string operator_frame_id = "operator";
  bool publish_hand_joints = false;  // true: joint_set "BODY_25_HANDS" (67 joints)
};

struct EstimatorStats {
  uint64_t frames = 0;
  uint64_t no_person = 0;         // frames without the tracked person
  uint64_t acquisitions = 0;      // tracks started
  uint64_t malformed_people = 0;  // body array of the wrong length
  uint64_t low_confidence = 0;    // keypoints below min_confidence / not detected
  uint64_t no_depth = 0;          // keypoints without a usable depth
  uint64_t holes_repaired = 0;    // invalid centre pixel repaired by the window
  uint64_t depth_gated = 0;       // rejected by the body / hand depth gate
  uint64_t jumps_rejected = 0;
  uint64_t hand_frames = 0;      // palm frames computed
  uint32_t persons_in_view = 0;  // last frame
};

class PoseEstimator {
 public:
  explicit PoseEstimator(EstimatorConfig cfg = {});

  // Estimates the tracked person of one matched pair into `out` (reused across calls).
  // header.source_stamp_ns is copied from the keypoints. An error means unusable input (bad
  // depth image, unknown body model, bad intrinsics); `out` is then not valid.
  Expected<void> estimate(const msg::Keypoints2D& keypoints, const msg::DepthImage& depth,
                          msg::Skeleton& out);

  const EstimatorStats& stats() const { return stats_; }
  const EstimatorConfig& config() const { return cfg_; }
  void reset();

 private:
  struct JointState {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    int64_t stamp_ns = 0;
    bool valid = false;
    int rejected = 0;
  };
  struct Point {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    double z = 0;
    float confidence = 0;
    bool present = false;
  };
  bool measure(const DepthView& d, const Intrinsics& k, double sx, double sy, float x, float y,
               float c, double offset_m, const SamplerConfig& sampler, Point& out);
  void gate_depth(Point* pts, size_t n, double gate_m);
  void gate_jumps(Point* pts, JointState* hist, size_t n, int64_t stamp_ns);

  EstimatorConfig cfg_;
  PersonSelector selector_;
  EstimatorStats stats_;
  std::array<JointState, kBody25> body_hist_{};
  std::array<JointState, 2 * kHandPoints> hand_hist_{};
  std::vector<PersonCandidate> candidates_;
  std::vector<size_t> candidate_person_;
};

}  // namespace mimic::pose_estimator
