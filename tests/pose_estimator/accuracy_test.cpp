// Pose estimator accuracy on the virtual RGB-D camera fed by real CMU motion (01_01: walking,
// jumping, turning round), with Kinect-like depth noise, holes, edge dropouts, 2D keypoint noise
// and occlusion. Reports mean / p95 3D joint error against the ground truth for the default
// estimator (median window) and for the naive single-pixel lookup, and checks that occluded
// keypoints are never published as present.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <numeric>

#include "mimic/motion/bvh.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/pose_estimator/estimator.hpp"
#include "mimic/pose_estimator/virtual_camera.hpp"

namespace mimic::pose_estimator {
namespace {

struct Stats {
  std::vector<double> body_mm, hand_mm, palm_deg;
  size_t body_visible = 0, body_present = 0, hand_visible = 0, hand_present = 0;
  size_t false_present = 0;  // present although the camera could not see it
  double mean(const std::vector<double>& v) const {
    return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  }
  double p95(std::vector<double> v) const {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<size_t>(0.95 * static_cast<double>(v.size())))];
  }
  double body_rate() const {
    return body_visible ? static_cast<double>(body_present) / static_cast<double>(body_visible) : 0;
  }
  double hand_rate() const {
    return hand_visible ? static_cast<double>(hand_present) / static_cast<double>(hand_visible) : 0;
  }
};

struct Variant {
  const char* name;
  SamplerMode mode;
  bool window_always;
  int hand_radius_px;
  double offset_scale;
  std::unique_ptr<PoseEstimator> estimator;
  Stats stats;
};

VirtualCameraConfig realistic_camera() {
  VirtualCameraConfig c;
  c.camera_in_operator = *look_at(Eigen::Vector3d(2.5, 0, 1.0), Eigen::Vector3d(0, 0, 1.0));
  c.keypoint_noise_px = 1.0;
  c.depth_noise = true;  // sigma 1.2 mm + 1.9 mm/m^2 (z - 0.4)^2: ~10 mm at 2.5 m
  c.dropout_probability = 0.02;
  c.hole_patches = 30;
  c.keypoint_hole_probability = 0.25;  // a zero disc near a quarter of the keypoints
  c.hole_radius_px = 3;
  c.edge_dropout_probability = 0.5;  // structured-light shadow band at silhouettes
  c.occlusion = true;
  c.occluded_confidence = 0.1f;  // OpenPose still reports occluded parts, with low confidence
  c.seed = 42;
  return c;
}

double angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / M_PI;
}

TEST(PoseEstimatorAccuracyTest, VirtualRgbdCameraWithRealCmuMotionNoiseAndHoles) {
  auto bvh = motion::Bvh::load(MIMIC_CMU_0101);
  ASSERT_TRUE(bvh) << bvh.error().message;
  const VirtualCameraConfig cam_cfg = realistic_camera();
  VirtualCamera camera(cam_cfg);

  std::vector<Variant> variants;
  // the default (cluster median, body window r=3, hands r=2), then the alternatives
  variants.push_back({"cluster_median", SamplerMode::cluster_median, true, 2, 1.0, nullptr, {}});
  variants.push_back(
      {"cluster_repair_only", SamplerMode::cluster_median, false, 2, 1.0, nullptr, {}});
  variants.push_back({"median", SamplerMode::median, true, 2, 1.0, nullptr, {}});
  // seed 003: average the neighbours of an invalid pixel, read valid pixels as they are
  variants.push_back({"seed003_mean_repair", SamplerMode::mean, false, 2, 1.0, nullptr, {}});
  variants.push_back(
      {"pixel", SamplerMode::pixel, false, 2, 1.0, nullptr, {}});  // the naive lookup
  variants.push_back({"no_surface_offset", SamplerMode::cluster_median, true, 2, 0.0, nullptr, {}});
  for (auto& v : variants) {
    EstimatorConfig e;
    e.sampler.mode = v.mode;
    e.sampler.window_always = v.window_always;
    e.hand_radius_px = v.hand_radius_px;
    e.joint_depth_offset_scale = v.offset_scale;
    e.output_operator_frame = true;
    e.camera_in_operator = cam_cfg.camera_in_operator;
    e.publish_hand_joints = true;
    v.estimator = std::make_unique<PoseEstimator>(e);
  }

  // 30 Hz camera over the whole 22.9 s recording (every 4th 120 Hz frame); debug and sanitizer
  // builds take every 24th (5 Hz) to stay within the test timeout
#ifdef MIMIC_ACCURACY_QUICK
  const size_t step = 24;
#else
  const size_t step = 4;
#endif
  VirtualFrame frame;
  msg::Skeleton out;
  size_t frames = 0;
  size_t palm_possible = 0;  // hands whose palm keypoints the camera sees
  for (size_t f = 0; f < bvh->frame_count(); f += step, ++frames) {
    auto body = body_keypoints(*bvh, bvh->pose(f), true);
    ASSERT_TRUE(body) << body.error().message;
    const int64_t stamp =
        static_cast<int64_t>(static_cast<double>(f) * bvh->frame_time_s() * 1e9);  // motion time
    camera.render({*body}, stamp, frame);
    const BodyKeypoints& truth = frame.truth_operator;
    for (const auto* vis : {&frame.left_hand_visible, &frame.right_hand_visible}) {
      bool ok = true;
      for (size_t i : {0, 1, 2, 5, 9, 13, 17}) ok = ok && (*vis)[i];
      palm_possible += ok;
    }
    for (auto& v : variants) {
      ASSERT_TRUE(v.estimator->estimate(frame.keypoints, frame.depth, out));
      ASSERT_EQ(out.joints().size(), 67u);
      ASSERT_EQ(out.header().source_stamp_ns(), stamp);
      Stats& s = v.stats;
      auto check = [&](size_t joint, bool visible, const Eigen::Vector3d& t,
                       std::vector<double>& err, size_t& n_visible, size_t& n_present) {
        const auto& j = out.joints()[joint];
        if (visible) ++n_visible;
        if (!j.present()) return;
        if (!visible) {
          ++s.false_present;
          return;
        }
        ++n_present;
        err.push_back(
            1000.0 *
            (Eigen::Vector3d(j.position().x(), j.position().y(), j.position().z()) - t).norm());
      };
      for (size_t i = 0; i < 25; ++i)
        check(i, frame.body_visible[i], truth.body[i], s.body_mm, s.body_visible, s.body_present);
      for (size_t i = 0; i < 21; ++i) {
        check(kLeftHandJointBase + i, frame.left_hand_visible[i], truth.left_hand[i], s.hand_mm,
              s.hand_visible, s.hand_present);
        check(kRightHandJointBase + i, frame.right_hand_visible[i], truth.right_hand[i], s.hand_mm,
              s.hand_visible, s.hand_present);
      }
      auto palm = [&](bool valid, const msg::Pose& p, const Eigen::Matrix3d& t) {
        if (!valid) return;
        const auto& o = p.orientation();
        s.palm_deg.push_back(
            angle_deg(Eigen::Quaterniond(o.w(), o.x(), o.y(), o.z()).toRotationMatrix(), t));
      };
      palm(out.left_hand_valid(), out.left_hand(), truth.left_palm);
      palm(out.right_hand_valid(), out.right_hand(), truth.right_palm);
    }
  }

  for (const auto& v : variants) {
    const Stats& s = v.stats;
    std::printf(
        "[accuracy] %-18s frames %zu | body: mean %.1f mm p95 %.1f mm, present %.1f%% of visible | "
        "hands: mean %.1f mm "
        "p95 %.1f mm, present %.1f%% | palm frames %zu, mean %.1f deg p95 %.1f deg | occluded "
        "published as present: %zu\n",
        v.name, frames, s.mean(s.body_mm), s.p95(s.body_mm), 100 * s.body_rate(), s.mean(s.hand_mm),
        s.p95(s.hand_mm), 100 * s.hand_rate(), s.palm_deg.size(), s.mean(s.palm_deg),
        s.p95(s.palm_deg), s.false_present);
    const std::string k = v.name;
    RecordProperty(k + "_body_mean_mm", std::to_string(s.mean(s.body_mm)));
    RecordProperty(k + "_body_p95_mm", std::to_string(s.p95(s.body_mm)));
    RecordProperty(k + "_body_present_pct", std::to_string(100 * s.body_rate()));
    RecordProperty(k + "_hand_mean_mm", std::to_string(s.mean(s.hand_mm)));
    RecordProperty(k + "_hand_p95_mm", std::to_string(s.p95(s.hand_mm)));
    RecordProperty(k + "_palm_mean_deg", std::to_string(s.mean(s.palm_deg)));
  }
  std::printf("[accuracy] palm keypoints visible in %zu of %zu hand views\n", palm_possible,
              2 * frames);
  RecordProperty("palm_visible_hand_views", std::to_string(palm_possible));
  std::fflush(stdout);

  const Stats& best = variants[0].stats;
  const Stats& repair_only = variants[1].stats;
  const Stats& plain_median = variants[2].stats;
  const Stats& mean = variants[3].stats;
  const Stats& pixel = variants[4].stats;
  const Stats& no_offset = variants[5].stats;
  // absent is absent: nothing the camera could not see is published as present, in any variant
  for (const auto& v : variants) EXPECT_EQ(v.stats.false_present, 0u) << v.name;
  // sensible bounds for a Kinect-class sensor at 2.5 m (seed 003 measured ~60 mm on a real rig)
  EXPECT_GT(best.body_mm.size(), 15 * frames) << "most of the 25 joints measured in every frame";
  EXPECT_LT(best.mean(best.body_mm), 30.0);
  EXPECT_LT(best.p95(best.body_mm), 70.0);
  EXPECT_GT(best.body_rate(), 0.97);
  EXPECT_LT(best.mean(best.hand_mm), 30.0);
  EXPECT_GT(best.hand_rate(), 0.85);
  EXPECT_GE(static_cast<double>(best.palm_deg.size()), 0.8 * static_cast<double>(palm_possible));
  EXPECT_LT(best.mean(best.palm_deg), 20.0);
  // the neighbourhood estimate beats the naive single-pixel lookup: holes repaired instead of
  // lost, and a smaller error (the window also averages the sensor noise away)
  EXPECT_GT(best.body_rate(), pixel.body_rate() + 0.05);
  EXPECT_GT(repair_only.body_rate(), pixel.body_rate() + 0.05);
  EXPECT_GT(best.hand_rate(), pixel.hand_rate() + 0.1);
  EXPECT_LT(best.mean(best.body_mm), pixel.mean(pixel.body_mm));
  EXPECT_LT(best.p95(best.body_mm), pixel.p95(pixel.body_mm));
  EXPECT_LT(best.mean(best.hand_mm), pixel.mean(pixel.hand_mm));
  // and the cluster median beats the plain median and the mean on thin parts (fingers)
  EXPECT_LT(best.mean(best.hand_mm), plain_median.mean(plain_median.hand_mm));
  EXPECT_LT(best.mean(best.hand_mm), mean.mean(mean.hand_mm));
  EXPECT_LT(best.mean(best.body_mm), mean.mean(mean.body_mm));
  // a camera sees skin: moving each point to its joint centre along the ray pays
  EXPECT_LT(best.mean(best.body_mm), no_offset.mean(no_offset.body_mm));
}

TEST(VirtualCameraTest,
     CleanDepthAtAVisibleKeypointIsItsSurfaceAndTheTruthProjectsOntoTheKeypoints) {
  auto bvh = motion::Bvh::load(MIMIC_CMU_0101);
  ASSERT_TRUE(bvh) << bvh.error().message;
  VirtualCameraConfig cfg;
  cfg.camera_in_operator = *look_at(Eigen::Vector3d(2.5, 0, 1.0), Eigen::Vector3d(0, 0, 1.0));
  VirtualCamera sut(cfg);
  auto body = body_keypoints(*bvh, bvh->pose(0), true);
  ASSERT_TRUE(body);
  VirtualFrame f;
  sut.render({*body}, 77, f);
  EXPECT_EQ(f.keypoints.header().source_stamp_ns(), 77);
  EXPECT_EQ(f.depth.header().source_stamp_ns(), 77);
  ASSERT_EQ(f.keypoints.people().size(), 1u);
  ASSERT_EQ(f.depth.data().size(), 640u * 480u * 2u);
  const auto& p = f.keypoints.people()[0];
  size_t visible = 0;
  for (size_t i = 0; i < 25; ++i) {
    if (!f.body_visible[i]) continue;
    ++visible;
    const auto uv = project(cfg.intrinsics, f.truth_camera.body[i]);
    ASSERT_TRUE(uv);
    EXPECT_NEAR(p.body()[i].x(), uv->x(), 1e-3);
    const size_t idx =
        static_cast<size_t>(std::lround(uv->y())) * 640 + static_cast<size_t>(std::lround(uv->x()));
    const double z = sut.clean_depth_m()[idx];
    EXPECT_LT(z, f.truth_camera.body[i].z() + 0.02)
        << "joint " << i << " is behind its own surface";
    EXPECT_GT(z, f.truth_camera.body[i].z() - 0.15) << "joint " << i << " is near the surface";
  }
  EXPECT_GE(visible, 15u) << "the performer faces the camera at the start";
  // the hands are BVH wrist frames + the template: wrist = BODY_25 wrist, palm 9-10 cm long
  EXPECT_TRUE(f.truth_operator.left_hand[0].isApprox(f.truth_operator.body[7], 1e-9));
  EXPECT_NEAR((f.truth_operator.left_hand[9] - f.truth_operator.left_hand[0]).norm(),
              hand_template()[9].norm(), 1e-9);
  EXPECT_NEAR(hand_template()[9].norm(), 0.095, 0.005);
  EXPECT_NEAR(f.truth_operator.left_palm.determinant(), 1.0, 1e-9);
  // the wall and the floor are rendered: a corner pixel has depth, none is beyond the wall
  EXPECT_GT(sut.clean_depth_m()[0], 0.5f);
  EXPECT_LE(*std::max_element(sut.clean_depth_m().begin(), sut.clean_depth_m().end()),
            4.5f + 1e-4f);
}

TEST(VirtualCameraTest, APersonInFrontOccludesTheOneBehind) {
  auto bvh = motion::Bvh::load(MIMIC_CMU_0101);
  ASSERT_TRUE(bvh) << bvh.error().message;
  VirtualCameraConfig cfg;
  cfg.camera_in_operator = *look_at(Eigen::Vector3d(2.5, 0, 1.0), Eigen::Vector3d(0, 0, 1.0));
  cfg.occluded_confidence = 0.0f;  // OpenPose's "not detected"
  VirtualCamera sut(cfg);
  const auto body = *body_keypoints(*bvh, bvh->pose(0), true);
  Eigen::Isometry3d closer = Eigen::Isometry3d::Identity();
  closer.translation() = Eigen::Vector3d(1.0, 0, 0);  // 1 m nearer the camera, same line of sight
  VirtualFrame alone, behind;
  sut.render({body}, 0, alone);
  sut.render({body, transformed(body, closer)}, 0, behind);
  ASSERT_EQ(behind.keypoints.people().size(), 2u);
  for (size_t i : {1u, 8u}) {  // neck, mid hip: visible alone, hidden behind the other torso
    EXPECT_TRUE(alone.body_visible[i]) << i;
    EXPECT_FALSE(behind.body_visible[i]) << i;
    EXPECT_EQ(behind.keypoints.people()[0].body()[i].confidence(), 0.0f);
    EXPECT_EQ(behind.keypoints.people()[0].body()[i].x(), 0.0f) << "not detected: 0,0,0";
    EXPECT_GT(behind.keypoints.people()[1].body()[i].confidence(), 0.5f)
        << "the one in front is seen";
  }
}

TEST(VirtualCameraTest, DepthNoiseGrowsWithDistanceSquaredAndDropoutsMakeZeroPixels) {
  auto measure = [](double wall_m, double dropout) {
    VirtualCameraConfig cfg;
    cfg.floor = false;
    cfg.background_m = wall_m;
    cfg.depth_noise = true;
    cfg.dropout_probability = dropout;
    cfg.camera_in_operator = *look_at(Eigen::Vector3d(2.5, 0, 1.0), Eigen::Vector3d(0, 0, 1.0));
    VirtualCamera sut(cfg);
    VirtualFrame f;
    sut.render({}, 0, f);
    double sum2 = 0;
    size_t n = 0, zeros = 0;
    for (size_t i = 0; i < f.depth.data().size() / 2; ++i) {
      const int mm = f.depth.data()[2 * i] | (f.depth.data()[2 * i + 1] << 8);
      if (mm == 0) {
        ++zeros;
        continue;
      }
      const double e = mm * 1e-3 - wall_m;
      sum2 += e * e;
      ++n;
    }
    return std::make_pair(std::sqrt(sum2 / static_cast<double>(n)),
                          static_cast<double>(zeros) / (640.0 * 480.0));
  };
  const auto near = measure(2.0, 0.0), far = measure(4.0, 0.05);
  EXPECT_NEAR(near.first, 0.0012 + 0.0019 * 1.6 * 1.6, 0.0005);  // 6.1 mm at 2 m
  EXPECT_NEAR(far.first, 0.0012 + 0.0019 * 3.6 * 3.6, 0.001);    // 25.8 mm at 4 m
  EXPECT_EQ(near.second, 0.0);
  EXPECT_NEAR(far.second, 0.05, 0.005);
}

}  // namespace
}  // namespace mimic::pose_estimator
