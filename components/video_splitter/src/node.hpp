#pragma once
// video_splitter: robot/camera (ColorImage) -> operator/stereo_view (CompressedImage, JPEG, side
// by side: left eye = left 80 % of the frame, right eye = right 80 %), newest frame wins, adapted
// to the loss the viewers report in their Health (docs/video.md).
#include <opencv2/core.hpp>

#include <memory>
#include <optional>
#include <string>

#include "mimic/core/runtime.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/video/jpeg.hpp"
#include "mimic/video_splitter/adaptive.hpp"
#include "mimic/video_splitter/stereo.hpp"

namespace mimic::video_splitter {

struct PredistortionConfig {
  bool enabled = false;
  double k1 = 0.22;
  double k2 = 0.24;
  template <class V>
  void visit(V& v) {
    v("enabled", enabled,
      "barrel pre-distortion of each eye (cancels a headset lens's pincushion)");
    v("k1", k1,
      "r_src = r (1 + k1 r^2 + k2 r^4), r = distance from the eye centre / half eye width",
      config::Range{-1, 2});
    v("k2", k2, "see k1", config::Range{-1, 2});
  }
};

struct JpegConfig {
  int quality = 80;
  bool fast_dct = true;
  template <class V>
  void visit(V& v) {
    v("quality", quality, "JPEG quality before any adaptation", config::Range{1, 100});
    v("fast_dct", fast_dct, "libjpeg-turbo fast integer DCT (faster, marginally less accurate)");
  }
};

struct AdaptiveConfig {
  bool enabled = true;
  std::string viewer_node = "viewer";
  double loss_high = 0.10;
  double loss_low = 0.03;
  double recover_s = 5.0;
  double hold_s = 1.5;
  int min_quality = 40;
  int quality_step = 10;
  double min_scale = 0.5;
  double scale_step = 0.75;
  int max_rate_divisor = 3;
  double retry_s = 30;
  int min_frames = 90;
  template <class V>
  void visit(V& v) {
    v("enabled", enabled,
      "adapt quality, size and rate to the loss the viewers report (mimic/health)");
    v("viewer_node", viewer_node,
      "Health.node_name of the viewers whose counters frames_received/frames_lost count");
    v("loss_high", loss_high, "a viewer's loss fraction above this steps one rung down",
      config::Range{0, 1});
    v("loss_low", loss_low, "loss below this for recover_s steps one rung back up",
      config::Range{0, 1});
    v("recover_s", recover_s, "time of low loss before stepping up", config::Range{0.1, 3600});
    v("hold_s", hold_s, "least time between two steps (lets the effect of a step show first)",
      config::Range{0, 600});
    v("min_quality", min_quality, "lowest JPEG quality", config::Range{1, 100});
    v("quality_step", quality_step, "quality decrement per rung", config::Range{1, 99});
    v("min_scale", min_scale, "smallest eye size, as a fraction of eye_width x eye_height",
      config::Range{0.05, 1});
    v("scale_step", scale_step, "each size rung multiplies the eye size by this",
      config::Range{0.1, 0.95});
    v("max_rate_divisor", max_rate_divisor, "lowest rate: every n-th input frame",
      config::Range{1, 30});
    v("min_frames", min_frames,
      "decide on the loss over at least this many frames (evidence against noise)",
      config::Range{1, 100000});
    v("retry_s", retry_s,
      "a step down that did not lower the loss is undone and not retried for this long",
      config::Range{0, 3600});
  }
};

struct VideoSplitterConfig {
  int eye_width = 640;
  int eye_height = 720;
  double eye_fraction = 0.8;
  std::string layout = "side_by_side";
  std::string interpolation = "linear";
  double max_rate_hz = 0;
  double stale_timeout_s = 1.0;
  int threads = 1;
  bool reliable = false;
  int output_max_message_bytes = 0;
  PredistortionConfig predistortion;
  JpegConfig jpeg;
  AdaptiveConfig adaptive;
  template <class V>
  void visit(V& v) {
    v("eye_width", eye_width, "pixels per eye (side_by_side output: 2 x eye_width)",
      config::Range{16, 4096});
    v("eye_height", eye_height, "pixels per eye", config::Range{16, 4096});
    v("eye_fraction", eye_fraction, "part of the frame width each eye shows (seed 002: 0.8)",
      config::Range{0.5, 1});
    v("layout", layout, "side_by_side (two eyes) | mono (whole frame, one eye size)",
      config::OneOf{{"side_by_side", "mono"}});
    v("interpolation", interpolation, "resize filter",
      config::OneOf{{"nearest", "linear", "area", "cubic"}});
    v("max_rate_hz", max_rate_hz, "most frames published per second (0 = every input frame)",
      config::Range{0, 240});
    v("stale_timeout_s", stale_timeout_s, "no camera frame for this long = status STALE",
      config::Range{0.05, 60});
    v("threads", threads, "OpenCV worker threads for resize / remap (1 = this thread only)",
      config::Range{1, 16});
    v("reliable", reliable,
      "publish reliable (keep last 1): lost fragments are repaired if the viewer is reliable too; "
      "default best effort (Qos video)");
    v("output_max_message_bytes", output_max_message_bytes,
      "0: publish on the node's participant; else on a second participant whose "
      "dds.max_message_bytes is this "
      "(e.g. 1472 towards a lossy link while the camera hop keeps large datagrams)",
      config::Range{0, 65500});
    v.section("predistortion", predistortion, "lens pre-distortion");
    v.section("jpeg", jpeg, "JPEG encoder (libjpeg-turbo)");
    v.section("adaptive", adaptive, "adaptation to the loss reported by the viewers");
  }
};

class VideoSplitterNode {
 public:
  static constexpr const char* kName = "video_splitter";
  static constexpr const char* kDescription =
      "video_splitter: robot/camera -> operator/stereo_view, side-by-side JPEG stereo for a "
      "headset "
      "(each eye shows 80 % of the frame), newest frame wins, adapted to viewer loss "
      "(docs/video.md).";
  using Config = VideoSplitterConfig;

  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context& ctx);

 private:
  void process(const msg::ColorImage& in, Context& ctx);
  void read_viewer_health();
  void update_status(Context& ctx);
  void report(Context& ctx, bool force);

  Config cfg_;
  std::unique_ptr<dds::Reader<msg::ColorImage>> in_;
  std::unique_ptr<dds::Reader<msg::Health>> health_in_;
  std::shared_ptr<dds::Participant> out_participant_;  // only with output_max_message_bytes
  std::unique_ptr<dds::Writer<msg::CompressedImage>> out_;
  std::optional<video::StereoComposer> composer_;
  std::optional<video::AdaptiveController> adapt_;
  video::JpegEncoder encoder_;
  msg::CompressedImage out_msg_;
  cv::Mat stereo_;
  int64_t min_period_ns_ = 0;
  int64_t last_publish_mono_ns_ = 0;
  int64_t last_input_mono_ns_ = 0;
  int64_t last_fault_mono_ns_ = 0;
  int64_t next_report_ns_ = 0;
  int last_level_ = 0;
  uint64_t last_undone_ = 0;
  std::string last_fault_;
  uint64_t frames_in_ = 0, frames_out_ = 0, skipped_rate_ = 0, skipped_adaptive_ = 0;
  uint64_t bad_size_ = 0, bad_encoding_ = 0, encode_errors_ = 0, stale_events_ = 0;
  uint64_t last_jpeg_bytes_ = 0, last_process_us_ = 0;
  double process_us_sum_ = 0;
  bool stale_ = true;
};

}  // namespace mimic::video_splitter
