#pragma once
// The headset image of seed 002 section 4.5: the left eye shows the left `eye_fraction` (80 %) of
// the camera frame, the right eye the right 80 %, each resized to the per-eye resolution and laid
// side by side; optionally pre-distorted (barrel) so a headset lens's pincushion cancels it.
// Pure image logic (OpenCV), no DDS.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <string>

#include "mimic/core/expected.hpp"

namespace mimic::video {

struct StereoOptions {
  int eye_width = 640;
  int eye_height = 720;
  double eye_fraction = 0.8;  // part of the frame width each eye shows (0.5..1)
  bool side_by_side = true;   // false: "mono", the whole frame resized to one eye's size
  bool predistort = false;    // barrel pre-distortion with k1, k2
  double k1 = 0.22;           // r' = r (1 + k1 r^2 + k2 r^4), r normalised to the half eye width
  double k2 = 0.24;
  int interpolation = cv::INTER_LINEAR;
};

// Checks the options (sizes, fraction, finite coefficients); the message names the key.
Expected<void> validate(const StereoOptions& o);

class StereoComposer {
 public:
  explicit StereoComposer(StereoOptions o) : o_(o) {}

  // The output size for an adaptive scale of the eye size (1 = configured); even, >= 16.
  cv::Size eye_size(double scale) const;
  cv::Size output_size(double scale) const;

  // Builds the output image from src (CV_8UC3 or CV_8UC1) into out (reallocated only when the
  // size or type changes). Pre-distortion maps are computed once per (frame size, eye size).
  void compose(const cv::Mat& src, double scale, cv::Mat& out);

  // Source rectangle that an eye shows (for documentation and tests).
  cv::Rect eye_source_rect(cv::Size frame, bool right_eye) const;

  const StereoOptions& options() const { return o_; }

 private:
  void eye(const cv::Mat& crop, cv::Mat dst);
  StereoOptions o_;
  cv::Size map_crop_{0, 0}, map_eye_{0, 0};
  cv::Mat map1_, map2_;
};

}  // namespace mimic::video
