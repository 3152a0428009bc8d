#pragma once
// Exactly one tracked person, chosen consistently frame to frame.
//
// Start (or after the track was lost): by default the most confident candidate (sum of its body
// keypoint confidences) gets a new person id; `nearest` takes the one closest to the camera and
// `central` the one nearest the image centre (an operator standing at the marked spot). Then each
// frame the candidate nearest to the track's last anchor (3D torso point; 2D torso centroid when
// depth is missing) within the gate keeps the id, whatever its position in OpenPose's people array
// and however confident a bystander is. When no candidate is within the gate the tracked person is
// "not in view" for that frame; after `lost_frames` such frames in a row the track is dropped and
// the most confident candidate is acquired with a new id. OpenPose's own person_id is not used: it
// is -1 unless tracking is on.
#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <vector>

namespace mimic::pose_estimator {

struct PersonCandidate {
  std::optional<Eigen::Vector3d> anchor_m;  // 3D torso anchor (camera frame)
  Eigen::Vector2d centroid_px{0, 0};        // 2D torso/body centroid
  double score = 0;                         // sum of confident body keypoint confidences
};

enum class AcquirePolicy { confidence, nearest, central };

struct SelectorConfig {
  AcquirePolicy acquire = AcquirePolicy::confidence;
  Eigen::Vector2d image_centre_px{319.5, 239.5};  // for `central`
  double gate_m = 0.5;                            // 3D gate around the track's last anchor
  double gate_px = 80;   // 2D gate when a 3D anchor is missing on either side
  int lost_frames = 15;  // frames without the tracked person before another is acquired
};

struct Selection {
  std::optional<size_t> index;  // chosen candidate, nullopt: tracked person not in view
  uint32_t person_id = 0;       // track id (0 before the first acquisition)
  bool acquired = false;        // a new track started this frame
};

class PersonSelector {
 public:
  explicit PersonSelector(SelectorConfig cfg = {}) : cfg_(cfg) {}
  Selection select(const std::vector<PersonCandidate>& candidates);
  void reset() {
    track_.reset();
    lost_ = 0;
  }
  void set_image_centre(const Eigen::Vector2d& c) { cfg_.image_centre_px = c; }
  bool tracking() const { return track_.has_value(); }
  uint32_t person_id() const { return id_; }
  uint64_t acquisitions() const { return acquisitions_; }

 private:
  struct Track {
    std::optional<Eigen::Vector3d> anchor_m;
    Eigen::Vector2d centroid_px;
  };
  Selection acquire(const std::vector<PersonCandidate>& c);
  SelectorConfig cfg_;
  std::optional<Track> track_;
  int lost_ = 0;
  uint32_t id_ = 0;
  uint64_t acquisitions_ = 0;
};

}  // namespace mimic::pose_estimator
