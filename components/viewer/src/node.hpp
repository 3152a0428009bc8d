#pragma once
// viewer: operator/stereo_view (CompressedImage, JPEG side by side) -> decoded (libjpeg-turbo) ->
// a window (SDL2; full screen on a chosen display) or headless; measures latency from the source
// stamp and, for the test pattern, from the marker in the decoded pixels (docs/video.md).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "display.hpp"
#include "mimic/core/runtime.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/video/jpeg.hpp"
#include "mimic/viewer/stats.hpp"

namespace mimic::viewer {

struct DisplayConfig {
  std::string mode = "window";
  bool fullscreen = false;
  int index = 0;
  int width = 0;
  int height = 0;
  int x = -1;
  int y = -1;
  std::string renderer = "auto";
  bool vsync = false;
  template <class V>
  void visit(V& v) {
    v("mode", mode, "window (SDL2) | headless (decode and measure only)",
      config::OneOf{{"window", "headless"}});
    v("fullscreen", fullscreen,
      "full screen on display `index` at its resolution (a headset's extended display)");
    v("index", index, "display (monitor) index, 0 = primary", config::Range{0, 15});
    v("width", width, "window width when not full screen (0 = the stream's frame width)",
      config::Range{0, 16384});
    v("height", height, "window height when not full screen (0 = the stream's frame height)",
      config::Range{0, 16384});
    v("x", x, "window x on the display (-1 = centred)", config::Range{-1, 16384});
    v("y", y, "window y on the display (-1 = centred)", config::Range{-1, 16384});
    v("renderer", renderer, "auto (SDL's best, GPU if any) | software",
      config::OneOf{{"auto", "software"}});
    v("vsync", vsync, "wait for vertical sync on present (adds up to one refresh of latency)");
  }
};

struct ViewerConfig {
  DisplayConfig display;
  bool overlay = false;
  double stale_timeout_s = 1.0;
  bool marker = true;
  double eye_fraction = 0.8;
  std::string stats_file;
  double stats_period_s = 5.0;
  double stats_skip_s = 0.0;
  double duration_s = 0.0;
  double first_frame_timeout_s = 0.0;
  bool reliable = false;
  std::string presented_topic = "operator/view_presented";
  int max_width = 8192;
  int max_height = 8192;
  template <class V>
  void visit(V& v) {
    v.section("display", display, "the window");
    v("overlay", overlay,
      "show latency and frame rate over the picture (key O toggles; F full screen; Q/Esc quit)");
    v("stale_timeout_s", stale_timeout_s,
      "no good frame for this long = stream stale (last frame stays, status STALE)",
      config::Range{0.05, 600});
    v("marker", marker,
      "decode the test pattern's time-stamp marker from the decoded pixels (glass-to-glass "
      "latency)");
    v("eye_fraction", eye_fraction,
      "eye_fraction of the splitter (where the marker sits in each eye)", config::Range{0.5, 1});
    v("stats_file", stats_file,
      "write the statistics as JSON to this file on exit (\"\" = no file)");
    v("stats_period_s", stats_period_s, "log a statistics line this often (0 = never)",
      config::Range{0, 3600});
    v("stats_skip_s", stats_skip_s,
      "leave the first seconds after the first frame out of the statistics (warm-up)",
      config::Range{0, 3600});
    v("duration_s", duration_s,
      "exit after measuring this long (after the skip; 0 = run until stopped)",
      config::Range{0, 1e6});
    v("first_frame_timeout_s", first_frame_timeout_s,
      "exit (writing the statistics) when no frame arrived this long after start (0 = wait "
      "forever)",
      config::Range{0, 1e6});
    v("reliable", reliable,
      "subscribe reliable (only matches a splitter with reliable: true; repairs lost fragments)");
    v("presented_topic", presented_topic,
      "publish a FramePresented per shown frame here (stamps for per-hop latency, `mimic latency`; "
      "\"\" = off)");
    v("max_width", max_width, "frames wider than this are rejected", config::Range{16, 16384});
    v("max_height", max_height, "frames higher than this are rejected", config::Range{16, 16384});
  }
};

class ViewerNode {
 public:
  static constexpr const char* kName = "viewer";
  static constexpr const char* kDescription =
      "viewer: shows operator/stereo_view (side-by-side JPEG) in a window or headless, measures "
      "glass-to-glass latency and delivery, keeps the last good frame when the stream is stale or "
      "damaged (docs/video.md).";
  using Config = ViewerConfig;

  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context& ctx);

 private:
  void on_frame(const msg::CompressedImage& m, int64_t received_wall_ns);
  // The capture stamp read from the pixels (0 = none read).
  int64_t decode_marker(const msg::CompressedImage& m, int64_t decoded_wall_ns);
  void update_status(Context& ctx);
  void update_overlay(bool force);
  void log_stats();
  std::string stats_json() const;
  bool measuring(int64_t source_stamp_ns) const;
  void report(Context& ctx, bool force);

  Config cfg_;
  std::unique_ptr<dds::Reader<msg::CompressedImage>> in_;
  std::unique_ptr<dds::Writer<msg::FramePresented>> presented_out_;
  std::unique_ptr<Display> display_;
  video::JpegDecoder decoder_;
  FrameCheckLimits limits_;
  std::vector<uint8_t> frame_, scratch_;  // last good frame (RGB) and the decode target
  int frame_w_ = 0, frame_h_ = 0;
  bool overlay_on_ = false;
  bool stale_ = true;
  bool dirty_ = false;
  int64_t last_good_mono_ns_ = 0;
  int64_t last_present_mono_ns_ = 0;
  int64_t next_overlay_ns_ = 0;
  int64_t next_stats_ns_ = 0;
  int64_t next_report_ns_ = 0;
  int64_t start_mono_ns_ = 0;
  std::string last_fault_;
  int64_t last_fault_mono_ns_ = 0;
  // Measurement window: from the first frame + stats_skip_s.
  int64_t first_frame_wall_ns_ = 0;
  int64_t measure_from_wall_ns_ = 0;
  int64_t measure_from_mono_ns_ = 0;
  int64_t last_frame_mono_ns_ = 0;
  bool measuring_ = false;
  uint64_t base_received_ = 0, base_lost_ = 0;
  // counters (whole run)
  uint64_t decoded_ = 0, corrupt_ = 0, bad_size_ = 0, bad_format_ = 0, stale_events_ = 0,
           presented_ = 0;
  uint64_t marker_ok_ = 0, marker_failed_ = 0, marker_mismatch_ = 0, marker_eye_mismatch_ = 0;
  uint64_t measured_decoded_ = 0;
  uint32_t last_quality_ = 0;
  size_t last_bytes_ = 0;
  // statistics (measurement window)
  SampleSet latency_us_, marker_latency_us_, present_latency_us_, decode_us_;
  Window recent_latency_us_{120}, recent_marker_us_{120};
  RateMeter fps_;
  std::optional<uint32_t> marker_first_, marker_last_;
  uint64_t marker_distinct_ = 0;
  std::optional<uint32_t> marker_prev_;
};

}  // namespace mimic::viewer
