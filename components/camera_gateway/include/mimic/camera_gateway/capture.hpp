#pragma once
// Frame sources of camera_gateway that go through OpenCV's VideoCapture: a device (V4L2 or any
// backend OpenCV has: index or path) and a video file (looping). Frames are bgr8.
#include <memory>
#include <string>

#include "mimic/core/expected.hpp"

namespace cv {
class Mat;
class VideoCapture;
}  // namespace cv

namespace mimic::camera_gateway {

struct CaptureRequest {
  std::string target;  // device: "0", "/dev/video0", a URL; file: a path
  bool is_file = false;
  int width = 0;  // requested size (devices; 0 = the device's default)
  int height = 0;
  double fps = 0;           // requested rate (devices; 0 = default)
  std::string api = "any";  // any | v4l2 | ffmpeg | gstreamer
};

class Capture {
 public:
  static Expected<std::unique_ptr<Capture>> open(const CaptureRequest& req);
  ~Capture();
  Capture(const Capture&) = delete;
  Capture& operator=(const Capture&) = delete;

  // Reads the next frame into out (bgr8). For a file at its end: false (see rewind()).
  bool read(cv::Mat& out);
  // Files: back to the first frame (reopens if seeking is not supported).
  bool rewind();
  double fps() const;  // as reported by the backend; 0 when unknown
  int width() const;
  int height() const;
  std::string describe() const;

 private:
  explicit Capture(CaptureRequest req);
  CaptureRequest req_;
  std::unique_ptr<cv::VideoCapture> cap_;
};

// Intrinsics of a pinhole camera with the principal point at the centre and square pixels, from
// the horizontal field of view.
struct PinholeIntrinsics {
  double fx, fy, cx, cy;
};
PinholeIntrinsics intrinsics_from_hfov(int width, int height, double hfov_deg);

}  // namespace mimic::camera_gateway
