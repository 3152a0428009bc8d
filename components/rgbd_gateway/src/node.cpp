// rgbd_gateway: OpenPose --write_json output + depth (16-bit PNG sequence or an OpenNI2 device)
// -> operator/keypoints_2d + operator/depth, with one source stamp per frame number.
#include <map>
#include <thread>

#include "mimic/core/runtime.hpp"
#include "mimic/core/ticker.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/rgbd_gateway/frame_files.hpp"
#include "mimic/rgbd_gateway/openni2_depth.hpp"
#include "mimic/rgbd_gateway/openpose_json.hpp"
#include "mimic/video/intrinsics_config.hpp"

namespace mimic::rgbd_gateway {
namespace {

msg::CameraIntrinsics to_msg(const video::IntrinsicsConfig& c) {
  msg::CameraIntrinsics k;
  k.width(static_cast<uint32_t>(c.width));
  k.height(static_cast<uint32_t>(c.height));
  k.fx(c.fx);
  k.fy(c.focal_y());
  k.cx(c.center_x());
  k.cy(c.center_y());
  return k;
}

class RgbdGatewayNode {
 public:
  static constexpr const char* kName = "rgbd_gateway";
  static constexpr const char* kDescription =
      "rgbd_gateway: OpenPose --write_json files (BODY_25 / COCO-18, hands) and depth frames "
      "(16-bit PNG "
      "sequence or OpenNI2) -> operator/keypoints_2d + operator/depth, one source stamp per frame.";
  struct Config {
    std::string openpose_dir;
    std::string openpose_suffix = "_keypoints.json";
    std::string depth_source = "png";
    std::string depth_dir;
    std::string depth_suffix = ".png";
    std::string openni2_uri;
    bool openni2_register = true;
    std::string mode = "replay";
    double rate_hz = 30;
    bool loop = false;
    bool exit_at_end = true;
    int count = 0;
    std::string stamp = "index";
    int depth_index_offset = 0;
    double keypoints_delay_ms = 0;
    std::string default_body_model = "BODY_25";
    int image_width = 0;
    int image_height = 0;
    video::IntrinsicsConfig intrinsics;
    double depth_unit_m = 0.001;
    std::string frame_id = "camera";
    double settle_ms = 300;
    double poll_ms = 5;
    int max_file_bytes = 16 << 20;
    int wait_readers = 0;
    double wait_readers_timeout_s = 10;
    std::string keypoints_topic = "operator/keypoints_2d";
    std::string depth_topic = "operator/depth";
    template <class V>
    void visit(V& v) {
      using config::OneOf;
      using config::Range;
      v("openpose_dir", openpose_dir, "directory OpenPose writes with --write_json (required)");
      v("openpose_suffix", openpose_suffix,
        "keypoint file name ending (the frame number is the last digits before it)");
      v("depth_source", depth_source,
        "png: a 16-bit PNG sequence; openni2: a device; none: keypoints only",
        OneOf{{"png", "openni2", "none"}});
      v("depth_dir", depth_dir, "directory of 16-bit depth PNGs (depth_source png)");
      v("depth_suffix", depth_suffix, "depth file name ending");
      v("openni2_uri", openni2_uri, "OpenNI2 device URI or .oni file ('' = any device)");
      v("openni2_register", openni2_register,
        "register depth to the colour camera when the device can");
      v("mode", mode,
        "replay: publish existing files at rate_hz; follow: publish new files as they appear",
        OneOf{{"replay", "follow"}});
      v("rate_hz", rate_hz, "replay rate (frames per second)", Range{0.01, 10000});
      v("loop", loop, "replay: start again after the last frame");
      v("exit_at_end", exit_at_end,
        "replay without loop: exit after the last frame (false: stay up, idle, until stopped)");
      v("count", count, "exit after this many frames (0: all / until stopped)", Range{0, 1e9});
      v("stamp", stamp,
        "index: one stamp per frame number (keypoints and depth equal); mtime: file modification "
        "time",
        OneOf{{"index", "mtime"}});
      v("keypoints_delay_ms", keypoints_delay_ms,
        "stamp mtime: subtracted from keypoint files' times (OpenPose's latency)", Range{0, 10000});
      v("depth_index_offset", depth_index_offset,
        "depth frame number = keypoints frame number + this", Range{-1e9, 1e9});
      v("default_body_model", default_body_model, "body_model of frames without people",
        OneOf{{"BODY_25", "COCO_18"}});
      v("image_width", image_width, "keypoint image width (0: intrinsics.width)", Range{0, 16384});
      v("image_height", image_height, "keypoint image height (0: intrinsics.height)",
        Range{0, 16384});
      v.section("intrinsics", intrinsics,
                "depth camera intrinsics (depth registered to the colour image)");
      v("depth_unit_m", depth_unit_m, "metres per PNG unit (0.001: millimetres)", Range{1e-6, 1});
      v("frame_id", frame_id, "header.frame_id of both streams");
      v("settle_ms", settle_ms,
        "follow: a file that does not parse is retried this long (still being written)",
        Range{0, 60000});
      v("poll_ms", poll_ms, "follow: directory poll period", Range{1, 10000});
      v("max_file_bytes", max_file_bytes, "larger files are rejected", Range{1024, 1 << 30});
      v("wait_readers", wait_readers,
        "before publishing, wait for this many readers of each topic (replays)", Range{0, 1000});
      v("wait_readers_timeout_s", wait_readers_timeout_s,
        "how long to wait for them, then start anyway", Range{0, 3600});
      v("keypoints_topic", keypoints_topic, "2D keypoints out (sensor_stream)");
      v("depth_topic", depth_topic, "depth out (video)");
    }
  };

  void configure(const Config& cfg, Context& ctx) {
    cfg_ = cfg;
    if (cfg.openpose_dir.empty())
      throw config::ConfigError("openpose_dir: required (the --write_json directory)");
    if (cfg.depth_source == "png" && cfg.depth_dir.empty())
      throw config::ConfigError("depth_dir: required for depth_source png");
    if (cfg.depth_source == "png" && !(cfg.intrinsics.fx > 0)) {
      throw config::ConfigError(
          "intrinsics.fx: required for PNG depth (the pose estimator deprojects with it)");
    }
    parse_opt_.default_body_model = cfg.default_body_model;
    depth_fmt_.intrinsics = to_msg(cfg.intrinsics);
    depth_fmt_.depth_unit_m = static_cast<float>(cfg.depth_unit_m);
    const int64_t settle = seconds_to_ns(cfg.settle_ms * 1e-3);
    if (cfg.mode == "replay") {
      auto k = list_frame_files(cfg.openpose_dir, cfg.openpose_suffix);
      if (!k) throw StartError("openpose_dir: " + k.error().message);
      if (k->empty())
        throw StartError("openpose_dir: no *" + cfg.openpose_suffix + " files in " +
                         cfg.openpose_dir);
      for (auto& f : *k) frames_[f.index].keypoints = f;
      if (cfg.depth_source == "png") {
        auto d = list_frame_files(cfg.depth_dir, cfg.depth_suffix);
        if (!d) throw StartError("depth_dir: " + d.error().message);
        if (d->empty())
          throw StartError("depth_dir: no *" + cfg.depth_suffix + " files in " + cfg.depth_dir);
        for (auto& f : *d) frames_[f.index - cfg.depth_index_offset].depth = f;
      }
      next_frame_ = frames_.begin();
    } else {
      keypoints_follow_ =
          std::make_unique<DirectoryFollower>(cfg.openpose_dir, cfg.openpose_suffix, settle);
      if (auto r = keypoints_follow_->skip_existing(); !r)
        throw StartError("openpose_dir: " + r.error().message);
      if (cfg.depth_source == "png") {
        depth_follow_ =
            std::make_unique<DirectoryFollower>(cfg.depth_dir, cfg.depth_suffix, settle);
        if (auto r = depth_follow_->skip_existing(); !r)
          throw StartError("depth_dir: " + r.error().message);
      }
    }
    if (cfg.depth_source == "openni2") {
      OpenNi2Options o;
      o.uri = cfg.openni2_uri;
      o.width = cfg.intrinsics.width;
      o.height = cfg.intrinsics.height;
      o.fps = static_cast<int>(cfg.rate_hz);
      o.register_to_color = cfg.openni2_register;
      auto dev = OpenNi2Depth::open(o);
      if (!dev) throw StartError("depth_source openni2: " + dev.error().message);
      openni_ = std::move(*dev);
      log().info("rgbd_gateway: OpenNI2 device {}", openni_->description());
    }
    auto& p = ctx.participant();
    keypoints_out_ = p.writer<msg::Keypoints2D>(cfg.keypoints_topic, dds::Qos::sensor_stream());
    depth_out_ = p.writer<msg::DepthImage>(cfg.depth_topic, dds::Qos::video());
    log().info("rgbd_gateway: {} {} (+ depth: {} {}) -> {}, {}; stamps by {}", cfg.mode,
               cfg.openpose_dir, cfg.depth_source,
               cfg.depth_source == "png" ? cfg.depth_dir : cfg.openni2_uri, keypoints_out_->topic(),
               depth_out_->topic(), cfg.stamp);
  }

  void activate(Context&) {
    if (cfg_.wait_readers > 0) {
      const auto n = static_cast<size_t>(cfg_.wait_readers);
      const auto t =
          std::chrono::milliseconds(static_cast<int64_t>(cfg_.wait_readers_timeout_s * 1000));
      const bool k = keypoints_out_->wait_for_readers(n, t);
      const bool d = cfg_.depth_source == "none" || depth_out_->wait_for_readers(n, t);
      if (!k || !d)
        log().warn("rgbd_gateway: fewer than {} readers after {} s; starting anyway", n,
                   cfg_.wait_readers_timeout_s);
      // the readers' side of the match (they see our writers) completes a moment later
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    // replay: a frame per period; follow: a directory poll per poll_ms
    tick_ = Ticker(cfg_.mode == "replay" ? seconds_to_ns(1.0 / cfg_.rate_hz)
                                         : seconds_to_ns(cfg_.poll_ms * 1e-3));
    tick_.start();
  }

  StepResult step(Context& ctx) {
    const StepResult r = cfg_.mode == "replay" ? replay_step() : follow_step();
    if (openni_) read_openni();
    ctx.set_counter("keypoints_published", keypoints_published_);
    ctx.set_counter("depth_published", depth_published_);
    ctx.set_counter("people", people_);
    ctx.set_counter("frames_without_people", empty_frames_);
    ctx.set_counter("json_broken", json_broken_);
    ctx.set_counter("depth_broken", depth_broken_);
    ctx.set_counter("files_retried", retried_);
    ctx.set_counter("loop_overruns", tick_.overruns());
    if (!last_error_.empty()) ctx.set_status(msg::STATUS_DEGRADED, last_error_);
    if (cfg_.count > 0 && frames_done_ >= static_cast<uint64_t>(cfg_.count))
      return StepResult::done;
    return r;
  }

  void deactivate(Context&) { openni_.reset(); }

 private:
  struct FramePair {
    std::optional<FrameFile> keypoints;
    std::optional<FrameFile> depth;
  };

  StepResult replay_step() {
    if (!tick_.wait()) return StepResult::running;
    if (next_frame_ == frames_.end()) {
      if (!cfg_.loop) return cfg_.exit_at_end ? StepResult::done : StepResult::running;
      next_frame_ = frames_.begin();
    }
    const int64_t now = wall_now_ns();
    const FramePair& f = next_frame_->second;
    if (f.depth) publish_depth(*f.depth, cfg_.stamp == "index" ? now : f.depth->mtime_ns);
    if (f.keypoints)
      publish_keypoints(*f.keypoints,
                        cfg_.stamp == "index" ? now : f.keypoints->mtime_ns - delay_ns());
    ++next_frame_;
    ++frames_done_;
    return StepResult::running;
  }

  int64_t delay_ns() const { return seconds_to_ns(cfg_.keypoints_delay_ms * 1e-3); }

  // One stamp per frame number: the wall clock when the first of its files was seen.
  int64_t stamp_of(int64_t index, int64_t mtime_ns) {
    if (cfg_.stamp == "mtime") return mtime_ns;
    auto [it, fresh] = index_stamp_.emplace(index, wall_now_ns());
    (void)fresh;
    while (index_stamp_.size() > 256) index_stamp_.erase(index_stamp_.begin());
    return it->second;
  }

  StepResult follow_step() {
    if (!tick_.wait()) return StepResult::running;
    if (depth_follow_) follow(*depth_follow_, true);
    follow(*keypoints_follow_, false);
    return StepResult::running;
  }

  void follow(DirectoryFollower& dir, bool depth) {
    auto files = dir.poll();
    if (!files) {
      error("cannot list " + dir.dir() + ": " + files.error().message);
      return;
    }
    for (const FrameFile& f : *files) {
      const int64_t index = depth ? f.index - cfg_.depth_index_offset : f.index;
      std::string why;
      const bool ok = depth ? load_depth(f, why) : load_keypoints(f, why);
      if (!ok) {
        if (dir.retry(f, mono_now_ns())) {
          ++retried_;
          return;  // maybe still being written: keep the order, try again next poll
        }
        broken(f, why, depth);
        continue;
      }
      dir.done(f);
      if (depth) {
        send_depth(stamp_of(index, f.mtime_ns));
      } else {
        send_keypoints(stamp_of(index, f.mtime_ns - delay_ns()));
        ++frames_done_;
      }
    }
  }

  bool load_keypoints(const FrameFile& f, std::string& why) {
    auto text = read_file(f.path, static_cast<size_t>(cfg_.max_file_bytes));
    if (!text) {
      why = text.error().message;
      return false;
    }
    auto parsed = parse_openpose_json(*text, parse_opt_);
    if (!parsed) {
      why = parsed.error().message;
      return false;
    }
    kp_.body_model(parsed->body_model);
    kp_.people(std::move(parsed->people));
    return true;
  }
  bool load_depth(const FrameFile& f, std::string& why) {
    auto bytes = read_file(f.path, static_cast<size_t>(cfg_.max_file_bytes));
    if (!bytes) {
      why = bytes.error().message;
      return false;
    }
    if (auto r = decode_depth_png(*bytes, depth_fmt_, depth_); !r) {
      why = r.error().message;
      return false;
    }
    return true;
  }
  void send_keypoints(int64_t stamp) {
    kp_.header().source_stamp_ns(stamp);
    kp_.header().frame_id(cfg_.frame_id);
    kp_.image_width(
        static_cast<uint32_t>(cfg_.image_width > 0 ? cfg_.image_width : cfg_.intrinsics.width));
    kp_.image_height(
        static_cast<uint32_t>(cfg_.image_height > 0 ? cfg_.image_height : cfg_.intrinsics.height));
    people_ += kp_.people().size();
    if (kp_.people().empty()) ++empty_frames_;
    keypoints_out_->write(kp_);
    ++keypoints_published_;
  }
  void send_depth(int64_t stamp) {
    depth_.header().source_stamp_ns(stamp);
    depth_.header().frame_id(cfg_.frame_id);
    depth_out_->write(depth_);
    ++depth_published_;
  }
  void publish_keypoints(const FrameFile& f, int64_t stamp) {
    std::string why;
    if (load_keypoints(f, why)) {
      send_keypoints(stamp);
    } else {
      broken(f, why, false);
    }
  }
  void publish_depth(const FrameFile& f, int64_t stamp) {
    std::string why;
    if (load_depth(f, why)) {
      send_depth(stamp);
    } else {
      broken(f, why, true);
    }
  }
  void broken(const FrameFile& f, const std::string& why, bool depth) {
    ++(depth ? depth_broken_ : json_broken_);
    error((depth ? "depth file " : "OpenPose file ") + f.path + " skipped: " + why);
  }
  void error(const std::string& e) {
    last_error_ = e;
    if (error_log_.ready()) log().error("rgbd_gateway: {}", e);
  }
  void read_openni() {
    depth_.intrinsics(depth_fmt_.intrinsics);
    auto r = openni_->read(depth_, cfg_.mode == "follow" ? 0 : 1);
    if (!r) {
      error(r.error().message);
      return;
    }
    if (*r) send_depth(wall_now_ns());
  }

  Config cfg_;
  ParseOptions parse_opt_;
  DepthFormat depth_fmt_;
  std::map<int64_t, FramePair> frames_;
  std::map<int64_t, FramePair>::iterator next_frame_;
  std::unique_ptr<DirectoryFollower> keypoints_follow_;
  std::unique_ptr<DirectoryFollower> depth_follow_;
  std::unique_ptr<OpenNi2Depth> openni_;
  std::map<int64_t, int64_t> index_stamp_;
  std::unique_ptr<dds::Writer<msg::Keypoints2D>> keypoints_out_;
  std::unique_ptr<dds::Writer<msg::DepthImage>> depth_out_;
  msg::Keypoints2D kp_;
  msg::DepthImage depth_;
  Ticker tick_;
  uint64_t frames_done_ = 0;
  uint64_t keypoints_published_ = 0, depth_published_ = 0, people_ = 0, empty_frames_ = 0;
  uint64_t json_broken_ = 0, depth_broken_ = 0, retried_ = 0;
  std::string last_error_;
  RateLimit error_log_{0.2};
};

}  // namespace
}  // namespace mimic::rgbd_gateway

int main(int argc, char** argv) {
  return mimic::run<mimic::rgbd_gateway::RgbdGatewayNode>(argc, argv);
}
