// Pose estimator cost per frame: 25 body + 42 hand keypoints on a 640x480 16UC1 depth image from
// the virtual RGB-D camera (real CMU motion, Kinect-like noise and holes). Prints figures; never
// asserts on time (docs/pose_estimation.md has the numbers and the machine).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include "mimic/motion/bvh.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/pose_estimator/estimator.hpp"
#include "mimic/pose_estimator/virtual_camera.hpp"
#include "mimic/rgbd_gateway/openpose_json.hpp"

namespace mimic::pose_estimator {
namespace {

VirtualCameraConfig camera_config() {
  VirtualCameraConfig c;
  c.camera_in_operator = *look_at(Eigen::Vector3d(2.5, 0, 1.0), Eigen::Vector3d(0, 0, 1.0));
  c.keypoint_noise_px = 1.0;
  c.depth_noise = true;
  c.dropout_probability = 0.02;
  c.hole_patches = 30;
  c.keypoint_hole_probability = 0.25;
  c.edge_dropout_probability = 0.5;
  c.occluded_confidence = 0.1f;
  return c;
}

const motion::Bvh& bvh() {
  static const motion::Bvh b = [] {
    auto r = motion::Bvh::load(MIMIC_CMU_0101);
    if (!r) {
      std::fprintf(stderr, "%s\n", r.error().message.c_str());
      std::exit(1);
    }
    return *r;
  }();
  return b;
}

// One rendered frame, with every keypoint (body + both hands) detected.
const VirtualFrame& frame() {
  static const VirtualFrame f = [] {
    VirtualCameraConfig c = camera_config();
    c.occlusion = false;  // all 67 keypoints confident: the worst case for the estimator
    VirtualCamera cam(c);
    VirtualFrame out;
    cam.render({*body_keypoints(bvh(), bvh().pose(600), true)}, 0, out);
    return out;
  }();
  return f;
}

void run(benchmark::State& state, EstimatorConfig cfg) {
  PoseEstimator sut(cfg);
  msg::Keypoints2D kp = frame().keypoints;
  const msg::DepthImage& depth = frame().depth;
  msg::Skeleton out;
  int64_t stamp = 0;
  for (auto _ : state) {
    kp.header().source_stamp_ns(stamp += 33'333'333);
    if (!sut.estimate(kp, depth, out)) state.SkipWithError("estimate failed");
    benchmark::DoNotOptimize(out);
  }
  size_t present = 0;
  for (const auto& j : out.joints()) present += j.present();
  state.counters["keypoints_in"] = 67;
  state.counters["joints_present"] = static_cast<double>(present);
  state.counters["palms"] = static_cast<double>(out.left_hand_valid() + out.right_hand_valid());
}

void BM_Estimate_Default(benchmark::State& s) { run(s, EstimatorConfig{}); }
void BM_Estimate_DefaultWithHandJointsOut(benchmark::State& s) {
  EstimatorConfig c;
  c.publish_hand_joints = true;
  run(s, c);
}
void BM_Estimate_PlainMedian(benchmark::State& s) {
  EstimatorConfig c;
  c.sampler.mode = SamplerMode::median;
  run(s, c);
}
void BM_Estimate_Mean(benchmark::State& s) {
  EstimatorConfig c;
  c.sampler.mode = SamplerMode::mean;
  run(s, c);
}
void BM_Estimate_SinglePixel(benchmark::State& s) {
  EstimatorConfig c;
  c.sampler.mode = SamplerMode::pixel;
  run(s, c);
}
void BM_Estimate_ClusterMedianRadius(benchmark::State& s) {
  EstimatorConfig c;
  c.sampler.radius_px = static_cast<int>(s.range(0));
  c.hand_radius_px = static_cast<int>(s.range(0));
  run(s, c);
}
void BM_Estimate_TwoPeople(benchmark::State& s) {
  PoseEstimator sut;
  msg::Keypoints2D kp = frame().keypoints;
  msg::Person2D other = kp.people()[0];
  for (auto& k : other.body()) k.x(k.x() * 0.5f);  // a second detection on the left
  kp.people().push_back(other);
  msg::Skeleton out;
  int64_t stamp = 0;
  for (auto _ : s) {
    kp.header().source_stamp_ns(stamp += 33'333'333);
    if (!sut.estimate(kp, frame().depth, out)) s.SkipWithError("estimate failed");
    benchmark::DoNotOptimize(out);
  }
}
void BM_VirtualCameraRender(benchmark::State& s) {
  VirtualCamera cam(camera_config());
  VirtualFrame out;
  const auto body = *body_keypoints(bvh(), bvh().pose(600), true);
  for (auto _ : s) {
    cam.render({body}, 0, out);
    benchmark::DoNotOptimize(out);
  }
}
void BM_OpenPoseJsonParse(benchmark::State& s) {
  auto flat = [](const std::vector<msg::Keypoint2D>& k) {
    std::string t = "[";
    for (size_t i = 0; i < k.size(); ++i) {
      t += (i ? "," : "") + std::to_string(k[i].x()) + "," + std::to_string(k[i].y()) + "," +
           std::to_string(k[i].confidence());
    }
    return t + "]";
  };
  const auto& p = frame().keypoints.people()[0];
  const std::string text =
      "{\"version\":1.3,\"people\":[{\"person_id\":[-1],\"pose_keypoints_2d\":" + flat(p.body()) +
      ",\"hand_left_keypoints_2d\":" + flat(p.left_hand()) +
      ",\"hand_right_keypoints_2d\":" + flat(p.right_hand()) + "}]}";
  for (auto _ : s) {
    auto r = rgbd_gateway::parse_openpose_json(text);
    benchmark::DoNotOptimize(r);
  }
  s.counters["bytes"] = static_cast<double>(text.size());
}

BENCHMARK(BM_Estimate_Default)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Estimate_DefaultWithHandJointsOut)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Estimate_PlainMedian)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Estimate_Mean)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Estimate_SinglePixel)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Estimate_ClusterMedianRadius)
    ->Arg(1)
    ->Arg(3)
    ->Arg(5)
    ->Arg(8)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Estimate_TwoPeople)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VirtualCameraRender)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenPoseJsonParse)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mimic::pose_estimator

BENCHMARK_MAIN();
