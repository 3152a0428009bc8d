// virtual_rgbd: plays a BVH recording through the virtual RGB-D camera and publishes what an
// RGB-D sensor + OpenPose would (operator/keypoints_2d, operator/depth) and the ground truth
// (operator/skeleton_truth, BODY_25), all three with the same header.source_stamp_ns.
#include <cmath>
#include <thread>

#include "mimic/core/runtime.hpp"
#include "mimic/core/ticker.hpp"
#include "mimic/motion/bvh.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/pose_estimator/virtual_camera.hpp"
#include "mimic/video/intrinsics_config.hpp"

namespace mimic::pose_estimator {
namespace {

Intrinsics to_intrinsics(const video::IntrinsicsConfig& c) {
  Intrinsics k;
  k.width = c.width;
  k.height = c.height;
  k.fx = c.fx;
  k.fy = c.focal_y();
  k.cx = c.center_x();
  k.cy = c.center_y();
  return k;
}

struct NoiseConfig {
  double keypoint_px = 0;
  bool depth = false;
  double dropout_probability = 0;
  int hole_patches = 0;
  double keypoint_hole_probability = 0;
  int hole_radius_px = 3;
  double edge_dropout_probability = 0;
  bool occlusion = true;
  double occluded_confidence = 0;
  int seed = 1;
  template <class V>
  void visit(V& v) {
    using config::Range;
    v("keypoint_px", keypoint_px, "2D keypoint noise sigma (px)", Range{0, 100});
    v("depth", depth, "Kinect-like axial depth noise, sigma = 1.2 mm + 1.9 mm/m^2 (z - 0.4 m)^2");
    v("dropout_probability", dropout_probability, "random invalid pixels (per pixel)",
      Range{0, 0.9});
    v("hole_patches", hole_patches, "invalid discs at random places per frame", Range{0, 10000});
    v("keypoint_hole_probability", keypoint_hole_probability,
      "per keypoint: an invalid disc near it", Range{0, 1});
    v("hole_radius_px", hole_radius_px, "radius of the invalid discs (1..r)", Range{1, 100});
    v("edge_dropout_probability", edge_dropout_probability,
      "invalid pixels along depth discontinuities", Range{0, 1});
    v("occlusion", occlusion, "keypoints hidden behind the body are occluded");
    v("occluded_confidence", occluded_confidence,
      "confidence of occluded keypoints (0: not detected, 0,0,0)", Range{0, 1});
    v("seed", seed, "random seed", Range{0, 2147483647});
  }
};

class VirtualRgbdNode {
 public:
  static constexpr const char* kName = "virtual_rgbd";
  static constexpr const char* kDescription =
      "virtual_rgbd: plays a BVH recording through a virtual RGB-D camera: operator/keypoints_2d, "
      "operator/depth and the ground truth operator/skeleton_truth, with equal source stamps.";
  struct Config {
    std::string bvh = "/usr/share/assimp/models/BVH/01_01.bvh";
    double rate_hz = 30;
    double speed = 1.0;
    double start_s = 0;
    int count = 0;
    bool loop = true;
    bool center_root = true;
    video::IntrinsicsConfig intrinsics{640, 480, 525, 525};  // a Kinect-like camera
    CameraPoseConfig camera_pose;
    double depth_unit_m = 0.001;
    double background_m = 4.5;
    bool floor = true;
    NoiseConfig noise;
    bool bystander = false;
    std::vector<double> bystander_offset_m{-0.5, 1.0, 0.0};
    double bystander_time_offset_s = 7.0;
    std::string truth_frame = "operator";
    std::string keypoints_topic = "operator/keypoints_2d";
    std::string depth_topic = "operator/depth";
    std::string truth_topic = "operator/skeleton_truth";
    template <class V>
    void visit(V& v) {
      using config::OneOf;
      using config::Range;
      v("bvh", bvh, "BVH motion file (CMU skeleton)");
      v("rate_hz", rate_hz, "camera frame rate", Range{0.1, 1000});
      v("speed", speed, "motion time per wall-clock time", Range{0.01, 100});
      v("start_s", start_s, "start time in the recording", Range{0, 1e6});
      v("count", count, "frames to publish, then exit (0: until stopped or the end without loop)",
        Range{0, 1e9});
      v("loop", loop, "restart at the end of the recording");
      v("center_root", center_root,
        "keep the performer's hips horizontally at the operator-frame origin");
      v.section("intrinsics", intrinsics, "pinhole intrinsics");
      v.section("camera_pose", camera_pose, "camera pose in the operator frame");
      v("depth_unit_m", depth_unit_m, "metres per depth unit (16UC1)", Range{1e-5, 1});
      v("background_m", background_m, "wall distance along the optical axis (0: none)",
        Range{0, 100});
      v("floor", floor, "render the floor (operator z = 0)");
      v.section("noise", noise, "sensor and detector imperfections");
      v("bystander", bystander,
        "a second person (the same recording, another moment) beside the operator");
      v("bystander_offset_m", bystander_offset_m,
        "bystander position offset in the operator frame [x, y, z]");
      v("bystander_time_offset_s", bystander_time_offset_s,
        "bystander plays the recording this much later", Range{0, 1e6});
      v("truth_frame", truth_frame, "frame of the ground truth", OneOf{{"operator", "camera"}});
      v("keypoints_topic", keypoints_topic, "2D keypoints out (sensor_stream)");
      v("depth_topic", depth_topic, "depth out (video)");
      v("truth_topic", truth_topic, "ground truth skeleton out (sensor_stream)");
    }
  };

  void configure(const Config& cfg, Context& ctx) {
    cfg_ = cfg;
    auto bvh = motion::Bvh::load(cfg.bvh);
    if (!bvh) throw StartError("bvh: " + bvh.error().message);
    if (bvh->frame_count() == 0) throw StartError("bvh: " + cfg.bvh + " has no frames");
    bvh_ = std::make_unique<motion::Bvh>(std::move(*bvh));
    if (cfg.bystander_offset_m.size() != 3)
      throw config::ConfigError("bystander_offset_m: needs 3 values");
    if (!(cfg.intrinsics.fx > 0))
      throw config::ConfigError("intrinsics.fx: the virtual camera needs a focal length > 0");
    VirtualCameraConfig vc;
    vc.intrinsics = to_intrinsics(cfg.intrinsics);
    auto pose = camera_pose(cfg.camera_pose);
    if (!pose) throw config::ConfigError("camera_pose." + pose.error().message);
    vc.camera_in_operator = *pose;
    vc.depth_unit_m = cfg.depth_unit_m;
    vc.background_m = cfg.background_m;
    vc.floor = cfg.floor;
    vc.keypoint_noise_px = cfg.noise.keypoint_px;
    vc.depth_noise = cfg.noise.depth;
    vc.dropout_probability = cfg.noise.dropout_probability;
    vc.hole_patches = cfg.noise.hole_patches;
    vc.keypoint_hole_probability = cfg.noise.keypoint_hole_probability;
    vc.hole_radius_px = cfg.noise.hole_radius_px;
    vc.edge_dropout_probability = cfg.noise.edge_dropout_probability;
    vc.occlusion = cfg.noise.occlusion;
    vc.occluded_confidence = static_cast<float>(cfg.noise.occluded_confidence);
    vc.seed = static_cast<uint64_t>(cfg.noise.seed);
    camera_ = std::make_unique<VirtualCamera>(vc);
    auto& p = ctx.participant();
    keypoints_out_ = p.writer<msg::Keypoints2D>(cfg.keypoints_topic, dds::Qos::sensor_stream());
    depth_out_ = p.writer<msg::DepthImage>(cfg.depth_topic, dds::Qos::video());
    truth_out_ = p.writer<msg::Skeleton>(cfg.truth_topic, dds::Qos::sensor_stream());
    log().info("virtual_rgbd: {} ({} frames at {:.1f} Hz) -> {}, {}, {} at {} Hz", cfg.bvh,
               bvh_->frame_count(), 1.0 / bvh_->frame_time_s(), keypoints_out_->topic(),
               depth_out_->topic(), truth_out_->topic(), cfg.rate_hz);
  }
  void activate(Context&) {
    tick_ = Ticker(seconds_to_ns(1.0 / cfg_.rate_hz));
    tick_.start();
  }

  StepResult step(Context& ctx) {
    if (!tick_.wait()) return StepResult::running;

    const double t = cfg_.start_s + static_cast<double>(frames_) / cfg_.rate_hz * cfg_.speed;
    auto frame_at = [&](double ts) -> std::optional<size_t> {
      const auto f = static_cast<size_t>(std::floor(ts / bvh_->frame_time_s()));
      if (f < bvh_->frame_count()) return f;
      if (!cfg_.loop) return std::nullopt;
      return f % bvh_->frame_count();
    };
    const auto f = frame_at(t);
    if (!f) return StepResult::done;
    std::vector<BodyKeypoints> people;
    auto op = body_keypoints(*bvh_, bvh_->pose(*f), cfg_.center_root);
    if (!op)
      throw std::runtime_error("bvh frame " + std::to_string(*f) + ": " + op.error().message);
    people.push_back(*op);
    if (cfg_.bystander) {
      const auto fb = frame_at(t + cfg_.bystander_time_offset_s);
      if (fb) {
        auto b = body_keypoints(*bvh_, bvh_->pose(*fb), true);
        if (b) {
          Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
          shift.translation() = Eigen::Vector3d(
              cfg_.bystander_offset_m[0], cfg_.bystander_offset_m[1], cfg_.bystander_offset_m[2]);
          people.push_back(transformed(*b, shift));
        }
      }
    }
    const int64_t stamp = wall_now_ns();
    camera_->render(people, stamp, frame_);
    depth_out_->write(frame_.depth);
    keypoints_out_->write(frame_.keypoints);
    fill_truth(stamp, static_cast<uint32_t>(people.size()));
    truth_out_->write(truth_);
    ++frames_;
    ctx.set_counter("frames", frames_);
    ctx.set_counter("loop_overruns", tick_.overruns());
    ctx.set_counter("bvh_frame", *f);
    if (cfg_.count > 0 && frames_ >= static_cast<uint64_t>(cfg_.count)) return StepResult::done;
    return StepResult::running;
  }
  void deactivate(Context&) {}

 private:
  void fill_truth(int64_t stamp, uint32_t persons) {
    const bool op = cfg_.truth_frame == "operator";
    const BodyKeypoints& b = op ? frame_.truth_operator : frame_.truth_camera;
    truth_.header().source_stamp_ns(stamp);
    truth_.header().frame_id(op ? "operator" : "camera");
    truth_.person_id(1);
    truth_.persons_in_view(persons);
    truth_.joint_set("BODY_25");
    truth_.joints().resize(25);
    for (size_t i = 0; i < 25; ++i) {
      auto& j = truth_.joints()[i];
      j.id(static_cast<uint32_t>(i));
      j.present(true);  // ground truth is always known; confidence says whether the camera sees it
      j.confidence(frame_.body_visible[i] ? 1.0f : 0.0f);
      j.position().x(b.body[i].x());
      j.position().y(b.body[i].y());
      j.position().z(b.body[i].z());
    }
    auto pose = [](const Eigen::Vector3d& p, const Eigen::Matrix3d& r) {
      msg::Pose m;
      const Eigen::Quaterniond q(r);
      m.position().x(p.x());
      m.position().y(p.y());
      m.position().z(p.z());
      m.orientation().w(q.w());
      m.orientation().x(q.x());
      m.orientation().y(q.y());
      m.orientation().z(q.z());
      return m;
    };
    truth_.left_hand_valid(true);
    truth_.left_hand(pose(b.left_hand[0], b.left_palm));
    truth_.right_hand_valid(true);
    truth_.right_hand(pose(b.right_hand[0], b.right_palm));
  }

  Config cfg_;
  std::unique_ptr<motion::Bvh> bvh_;
  std::unique_ptr<VirtualCamera> camera_;
  std::unique_ptr<dds::Writer<msg::Keypoints2D>> keypoints_out_;
  std::unique_ptr<dds::Writer<msg::DepthImage>> depth_out_;
  std::unique_ptr<dds::Writer<msg::Skeleton>> truth_out_;
  VirtualFrame frame_;
  msg::Skeleton truth_;
  Ticker tick_;
  uint64_t frames_ = 0;
};

}  // namespace
}  // namespace mimic::pose_estimator

int main(int argc, char** argv) {
  return mimic::run<mimic::pose_estimator::VirtualRgbdNode>(argc, argv);
}
