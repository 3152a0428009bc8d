#pragma once
// camera_gateway: publishes colour frames with intrinsics and capture stamps on "robot/camera"
// from a camera device (OpenCV VideoCapture: V4L2 or any backend), a looping video file, or the
// time-stamped test pattern (docs/video.md).
#include <opencv2/core.hpp>

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "mimic/camera_gateway/capture.hpp"
#include "mimic/core/runtime.hpp"
#include "mimic/msg/all.hpp"

namespace mimic::camera_gateway {

struct FileConfig {
  std::string path = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
  bool loop = true;
  template <class V>
  void visit(V& v) {
    v("path", path, "video file to play (any format OpenCV's videoio reads)");
    v("loop", loop, "start again at the end (false: stop publishing, status STALE)");
  }
};

struct DeviceConfig {
  std::string target = "0";
  std::string api = "any";
  double reopen_period_s = 1.0;
  template <class V>
  void visit(V& v) {
    v("target", target, "camera index (\"0\"), device path (/dev/video0) or URL");
    v("api", api, "OpenCV capture backend", config::OneOf{{"any", "v4l2", "ffmpeg", "gstreamer"}});
    v("reopen_period_s", reopen_period_s,
      "after the camera disappears, try to reopen it this often", config::Range{0.1, 60});
  }
};

struct CameraGatewayConfig {
  std::string source = "pattern";
  double rate_hz = 30;
  int width = 0;
  int height = 0;
  std::string frame_id = "camera";
  double fov_deg = 60.97;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double stale_timeout_s = 1.0;
  int max_frames = 0;
  bool pattern_text = true;
  FileConfig file;
  DeviceConfig device;
  template <class V>
  void visit(V& v) {
    v("source", source, "pattern (time-stamped test pattern) | file (video file) | device (camera)",
      config::OneOf{{"pattern", "file", "device"}});
    v("rate_hz", rate_hz,
      "pattern: frame rate; file: playback rate (0 = the file's own); device: requested rate (0 = "
      "default)",
      config::Range{0, 240});
    v("width", width,
      "pattern: frame width (0 = 640); file/device: output width (0 = native; device: also "
      "requested)",
      config::Range{0, 7680});
    v("height", height, "pattern: frame height (0 = 480); file/device: output height (0 = native)",
      config::Range{0, 4320});
    v("frame_id", frame_id, "header.frame_id of the frames");
    v("fov_deg", fov_deg,
      "horizontal field of view for the intrinsics when fx is 0 (NAO V5 head camera: 60.97)",
      config::Range{1, 179});
    v("fx", fx, "focal length x in pixels of the published size (0 = from fov_deg)",
      config::Range{0, 1e6});
    v("fy", fy, "focal length y in pixels (0 = fx)", config::Range{0, 1e6});
    v("cx", cx, "principal point x (0 = width / 2)", config::Range{0, 1e5});
    v("cy", cy, "principal point y (0 = height / 2)", config::Range{0, 1e5});
    v("stale_timeout_s", stale_timeout_s, "device/file: no frame for this long = status STALE",
      config::Range{0.05, 60});
    v("max_frames", max_frames, "stop after publishing this many frames (0 = never)",
      config::Range{0, 1e9});
    v("pattern_text", pattern_text,
      "pattern: also print the frame number and time as text (for people)");
    v.section("file", file, "source file");
    v.section("device", device, "source device");
  }
};

// A camera read on its own thread (a device read blocks); the newest frame waits for the node.
class DeviceReader {
 public:
  DeviceReader(CaptureRequest req, double reopen_period_s, std::unique_ptr<Capture> first);
  ~DeviceReader();
  // Waits up to timeout_ms for a frame newer than the last taken; swaps it into out.
  bool take(cv::Mat& out, int64_t& stamp_ns, int timeout_ms);
  bool connected() const { return connected_.load(); }
  uint64_t read_errors() const { return read_errors_.load(); }
  uint64_t reopens() const { return reopens_.load(); }
  std::string last_error() const;

 private:
  void run();
  CaptureRequest req_;
  int64_t reopen_period_ns_;
  std::unique_ptr<Capture> cap_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> connected_{true};
  std::atomic<uint64_t> read_errors_{0};
  std::atomic<uint64_t> reopens_{0};
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  cv::Mat frame_;
  int64_t stamp_ns_ = 0;
  bool fresh_ = false;
  std::string error_;
};

class CameraGatewayNode {
 public:
  static constexpr const char* kName = "camera_gateway";
  static constexpr const char* kDescription =
      "camera_gateway: publishes colour frames (bgr8, intrinsics, capture stamps) on robot/camera "
      "from a "
      "camera, a video file or the time-stamped test pattern (docs/video.md).";
  using Config = CameraGatewayConfig;

  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context& ctx);

 private:
  StepResult step_pattern(Context& ctx);
  StepResult step_file(Context& ctx);
  StepResult step_device(Context& ctx);
  bool wait_tick();  // paces pattern and file; false while not yet time
  void publish_mat(const cv::Mat& bgr, int64_t stamp_ns);
  void publish();
  void set_intrinsics(int w, int h);
  void report(Context& ctx, bool force);

  Config cfg_;
  std::unique_ptr<dds::Writer<msg::ColorImage>> out_;
  msg::ColorImage msg_;
  int64_t period_ns_ = 0;
  int64_t next_tick_ns_ = 0;
  int64_t last_frame_mono_ns_ = 0;
  int64_t next_report_ns_ = 0;
  uint64_t published_ = 0;
  uint64_t file_loops_ = 0;
  uint64_t read_errors_ = 0;
  int intr_w_ = -1, intr_h_ = -1;
  std::unique_ptr<Capture> file_;
  bool file_ended_ = false;
  std::unique_ptr<DeviceReader> device_;
  cv::Mat frame_, resized_;
};

}  // namespace mimic::camera_gateway
