#pragma once
#include <condition_variable>
#include <memory>
#include <mutex>

#include "mimic/core/runtime.hpp"
#include "mimic/core/wakeup.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/pose_estimator/estimator.hpp"
#include "mimic/pose_estimator/node_config.hpp"
#include "mimic/pose_estimator/stamp_matcher.hpp"

namespace mimic::pose_estimator {

class PoseEstimatorNode {
 public:
  static constexpr const char* kName = "pose_estimator";
  static constexpr const char* kDescription =
      "pose_estimator: 2D keypoints (operator/keypoints_2d) + depth (operator/depth), matched by "
      "source "
      "stamp, -> 3D skeleton of one tracked person (operator/skeleton).";
  using Config = NodeConfig;

  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context& ctx);

 private:
  // first, so they outlive the readers whose middleware callbacks use them
  Wakeup wakeup_;
  Config cfg_;
  std::unique_ptr<PoseEstimator> estimator_;
  std::unique_ptr<StampMatcher<msg::Keypoints2D, msg::DepthImage>> matcher_;
  std::unique_ptr<dds::Reader<msg::Keypoints2D>> keypoints_in_;
  std::unique_ptr<dds::Reader<msg::DepthImage>> depth_in_;
  std::unique_ptr<dds::Writer<msg::Skeleton>> skeleton_out_;
  msg::Skeleton skeleton_;
  uint64_t published_ = 0;
  uint64_t bad_input_ = 0;
  RateLimit bad_log_{2.0};
};

}  // namespace mimic::pose_estimator
