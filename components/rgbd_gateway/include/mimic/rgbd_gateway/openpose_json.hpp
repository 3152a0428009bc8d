#pragma once
// OpenPose `--write_json DIR` output: one file per frame,
//   {"version": 1.3, "people": [{"person_id": [-1], "pose_keypoints_2d": [x, y, c, ...],
//     "face_keypoints_2d": [...], "hand_left_keypoints_2d": [...], "hand_right_keypoints_2d":
//     [...], "pose_keypoints_3d": [], ...}]}
// Body: 25 triples (BODY_25) or 18 (COCO-18), labelled in body_model (not converted; the pose
// estimator converts COCO-18 to BODY_25). Hands: 21 triples or empty. Face and 3D arrays are
// ignored. Undetected parts are 0,0,0 and kept as such (confidence 0). The file's input is
// untrusted: every shape and number is checked, and an error says what is wrong where.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/msg/all.hpp"

namespace mimic::rgbd_gateway {

struct OpenPoseFrame {
  std::string body_model;  // "BODY_25" or "COCO_18"
  std::vector<msg::Person2D> people;
};

struct ParseOptions {
  std::string default_body_model = "BODY_25";  // for a frame without people
  size_t max_people = 64;
};

Expected<OpenPoseFrame> parse_openpose_json(std::string_view text, const ParseOptions& opt = {});

// The frame number in an OpenPose file name: the last run of digits
// ("video_000000000042_keypoints.json" -> 42, "depth_0042.png" -> 42); nullopt without digits.
std::optional<int64_t> frame_index(std::string_view filename);

}  // namespace mimic::rgbd_gateway
