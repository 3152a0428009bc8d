#include "mimic/camera_gateway/capture.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cctype>
#include <cmath>

namespace mimic::camera_gateway {
namespace {

int api_id(const std::string& api) {
  if (api == "v4l2") return cv::CAP_V4L2;
  if (api == "ffmpeg") return cv::CAP_FFMPEG;
  if (api == "gstreamer") return cv::CAP_GSTREAMER;
  return cv::CAP_ANY;
}

bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (std::isdigit(static_cast<unsigned char>(c)) == 0) return false;
  }
  return true;
}

}  // namespace

Capture::Capture(CaptureRequest req)
    : req_(std::move(req)), cap_(std::make_unique<cv::VideoCapture>()) {}
Capture::~Capture() = default;

Expected<std::unique_ptr<Capture>> Capture::open(const CaptureRequest& req) {
  std::unique_ptr<Capture> c(new Capture(req));
  bool ok = false;
  try {
    if (!req.is_file && all_digits(req.target)) {
      ok = c->cap_->open(std::stoi(req.target), api_id(req.api));
    } else {
      ok = c->cap_->open(req.target, api_id(req.api));
    }
  } catch (const cv::Exception& e) {
    return fail(std::string(req.is_file ? "video file '" : "camera '") + req.target +
                "': " + e.what());
  }
  if (!ok || !c->cap_->isOpened()) {
    return fail(std::string(req.is_file ? "cannot open video file '" : "cannot open camera '") +
                req.target + "' (OpenCV backend " + req.api + ")");
  }
  if (!req.is_file) {
    if (req.width > 0) c->cap_->set(cv::CAP_PROP_FRAME_WIDTH, req.width);
    if (req.height > 0) c->cap_->set(cv::CAP_PROP_FRAME_HEIGHT, req.height);
    if (req.fps > 0) c->cap_->set(cv::CAP_PROP_FPS, req.fps);
  }
  return c;
}

bool Capture::read(cv::Mat& out) {
  try {
    if (!cap_->read(out) || out.empty()) return false;
  } catch (const cv::Exception&) {
    return false;
  }
  if (out.depth() != CV_8U) return false;
  if (out.channels() == 1) {
    cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
  } else if (out.channels() == 4) {
    cv::cvtColor(out, out, cv::COLOR_BGRA2BGR);
  } else if (out.channels() != 3) {
    return false;
  }
  return true;
}

bool Capture::rewind() {
  try {
    if (cap_->set(cv::CAP_PROP_POS_FRAMES, 0)) return true;
    cap_->release();
    return cap_->open(req_.target, api_id(req_.api));
  } catch (const cv::Exception&) {
    return false;
  }
}

double Capture::fps() const {
  const double f = cap_->get(cv::CAP_PROP_FPS);
  return std::isfinite(f) && f > 0 && f < 1000 ? f : 0.0;
}
int Capture::width() const { return static_cast<int>(cap_->get(cv::CAP_PROP_FRAME_WIDTH)); }
int Capture::height() const { return static_cast<int>(cap_->get(cv::CAP_PROP_FRAME_HEIGHT)); }

std::string Capture::describe() const {
  std::string backend;
  try {
    backend = cap_->getBackendName();
  } catch (const cv::Exception&) {
    backend = "?";
  }
  return (req_.is_file ? "file " : "camera ") + req_.target + " (" + backend + ", " +
         std::to_string(width()) + "x" + std::to_string(height()) + ")";
}

PinholeIntrinsics intrinsics_from_hfov(int width, int height, double hfov_deg) {
  const double half = hfov_deg * M_PI / 360.0;
  const double f = 0.5 * width / std::tan(half);
  return {f, f, 0.5 * width, 0.5 * height};
}

}  // namespace mimic::camera_gateway
