// Pose estimator logic on hand-computed cases: deprojection, depth repair at an edge (median vs
// mean), person selection, palm frames, stamp matching, and the estimator end to end on
// synthetic keypoints + depth.
#include <gtest/gtest.h>

#include <cmath>

#include "mimic/msg/all.hpp"
#include "mimic/pose_estimator/depth_sampler.hpp"
#include "mimic/pose_estimator/estimator.hpp"
#include "mimic/pose_estimator/geometry.hpp"
#include "mimic/pose_estimator/hand_frame.hpp"
#include "mimic/pose_estimator/person_selector.hpp"
#include "mimic/pose_estimator/stamp_matcher.hpp"

namespace mimic::pose_estimator {
namespace {

// A 16UC1 depth image (millimetres) filled by f(x, y) in metres (0 = invalid).
template <class F>
msg::DepthImage depth_image(int w, int h, F f, const Intrinsics& k) {
  msg::DepthImage m;
  m.width(static_cast<uint32_t>(w));
  m.height(static_cast<uint32_t>(h));
  m.step(static_cast<uint32_t>(2 * w));
  m.encoding("16UC1");
  m.depth_unit_m(0.001f);
  msg::CameraIntrinsics ki;
  ki.width(static_cast<uint32_t>(w));
  ki.height(static_cast<uint32_t>(h));
  ki.fx(k.fx);
  ki.fy(k.fy);
  ki.cx(k.cx);
  ki.cy(k.cy);
  m.intrinsics(ki);
  m.data().resize(static_cast<size_t>(2 * w * h));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const auto mm = static_cast<uint16_t>(std::lround(f(x, y) * 1000.0));
      const size_t i = static_cast<size_t>(y * w + x);
      m.data()[2 * i] = static_cast<uint8_t>(mm & 0xff);
      m.data()[2 * i + 1] = static_cast<uint8_t>(mm >> 8);
    }
  }
  return m;
}

msg::Keypoint2D kp(float x, float y, float c) {
  msg::Keypoint2D k;
  k.x(x);
  k.y(y);
  k.confidence(c);
  return k;
}

TEST(DeprojectTest, PixelAndDepthGiveTheCameraFramePointAndProjectBack) {
  Intrinsics k;
  k.fx = 500;
  k.fy = 400;
  k.cx = 320;
  k.cy = 240;
  const Eigen::Vector3d sut = deproject(k, 420, 140, 2.0);
  EXPECT_NEAR(sut.x(), 0.4, 1e-12);   // (420 - 320) / 500 * 2
  EXPECT_NEAR(sut.y(), -0.5, 1e-12);  // (140 - 240) / 400 * 2: above the centre is -y (y down)
  EXPECT_NEAR(sut.z(), 2.0, 1e-12);
  const auto uv = project(k, sut);
  ASSERT_TRUE(uv);
  EXPECT_NEAR(uv->x(), 420, 1e-9);
  EXPECT_NEAR(uv->y(), 140, 1e-9);
  EXPECT_FALSE(project(k, Eigen::Vector3d(0, 0, -1)));
}

TEST(DeprojectTest, LookAtGivesAnOpticalFrameWithImageDownAlongMinusZ) {
  // camera 2.5 m in front of the operator (operator x forward), looking back at them
  auto sut = look_at(Eigen::Vector3d(2.5, 0, 1), Eigen::Vector3d(0, 0, 1));
  ASSERT_TRUE(sut);
  EXPECT_TRUE(sut->linear().col(2).isApprox(Eigen::Vector3d(-1, 0, 0)));  // optical axis
  EXPECT_TRUE(
      sut->linear().col(0).isApprox(Eigen::Vector3d(0, 1, 0)));  // image right = operator left
  EXPECT_TRUE(sut->linear().col(1).isApprox(Eigen::Vector3d(0, 0, -1)));  // image down
  EXPECT_NEAR(sut->linear().determinant(), 1.0, 1e-12);
  EXPECT_FALSE(look_at(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, 3)));  // along "up"
  CameraPoseConfig bad;
  bad.position_m = {1, 2};
  EXPECT_FALSE(camera_pose(bad));
}

class DepthEdgeTest : public testing::Test {
 protected:
  // A limb at 1.0 m for x < 32, the wall at 3.0 m for x >= 32; a zero hole of radius 1 at (30, 20).
  void SetUp() override {
    img_ = depth_image(
        64, 40,
        [](int x, int y) {
          if ((x - 30) * (x - 30) + (y - 20) * (y - 20) <= 1) return 0.0;
          return x < 32 ? 1.0 : 3.0;
        },
        k_);
    auto v = view_of(img_);
    ASSERT_TRUE(v) << v.error().message;
    view_ = *v;
  }
  Intrinsics k_;
  msg::DepthImage img_;
  DepthView view_;
};

TEST_F(DepthEdgeTest, MedianRepairsAHoleNextToAnEdgeWithTheLimbDepthAndMeanDoesNot) {
  SamplerConfig cfg;
  cfg.radius_px = 3;  // columns 27..33: five on the limb, two on the wall
  cfg.mode = SamplerMode::median;
  const auto median = sample_depth(view_, 30, 20, cfg);
  cfg.mode = SamplerMode::mean;
  const auto mean = sample_depth(view_, 30, 20, cfg);
  ASSERT_TRUE(median && mean);
  EXPECT_TRUE(median->repaired);
  EXPECT_NEAR(median->z_m, 1.0, 1e-3);
  EXPECT_GT(std::abs(mean->z_m - 1.0), 0.3)
      << "mean lands in mid-air between limb and wall: " << mean->z_m;
  RecordProperty("edge_median_m", std::to_string(median->z_m));
  RecordProperty("edge_mean_m", std::to_string(mean->z_m));
}

TEST_F(DepthEdgeTest, PixelLookupOfAHoleIsAbsentAndValidPixelsAreReadExactly) {
  SamplerConfig cfg;
  cfg.mode = SamplerMode::pixel;
  EXPECT_FALSE(sample_depth(view_, 30, 20, cfg)) << "a hole is not measured";
  const auto wall = sample_depth(view_, 40.4f, 10.0f, cfg);
  ASSERT_TRUE(wall);
  EXPECT_NEAR(wall->z_m, 3.0, 1e-6);  // 16UC1 with a float unit
  EXPECT_FALSE(sample_depth(view_, -1, 10, cfg)) << "outside the image";
  EXPECT_FALSE(sample_depth(view_, 64, 10, cfg));
  EXPECT_FALSE(sample_depth(view_, NAN, 10, cfg));
  cfg.mode = SamplerMode::median;
  cfg.window_always = false;
  const auto centre = sample_depth(view_, 31, 5, cfg);  // valid centre next to the edge: kept
  ASSERT_TRUE(centre);
  EXPECT_FALSE(centre->repaired);
  EXPECT_NEAR(centre->z_m, 1.0, 1e-6);
}

TEST(DepthViewTest, MalformedImagesAreClearErrors) {
  Intrinsics k;
  auto img = depth_image(
      8, 4, [](int, int) { return 1.0; }, k);
  img.data().resize(10);
  auto r = view_of(img);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("bytes"), std::string::npos) << r.error().message;
  img = depth_image(
      8, 4, [](int, int) { return 1.0; }, k);
  img.encoding("rgb8");
  EXPECT_FALSE(view_of(img));
  img.encoding("16UC1");
  img.step(4);
  EXPECT_FALSE(view_of(img));
}

// A planar left hand: wrist at the origin, fingers along +x, thumb towards +y, palm facing +z.
HandPoints planar_left_hand() {
  HandPoints p;
  p.fill(Eigen::Vector3d::Zero());
  p[1] = {0.025, 0.025, 0};
  p[2] = {0.045, 0.045, 0};
  p[3] = {0.065, 0.055, 0};
  p[4] = {0.085, 0.060, 0};
  p[5] = {0.090, 0.030, 0};
  p[9] = {0.095, 0.010, 0};
  p[13] = {0.090, -0.010, 0};
  p[17] = {0.080, -0.030, 0};
  for (int f = 0; f < 4; ++f) {
    const size_t base = static_cast<size_t>(5 + 4 * f);
    for (size_t j = 1; j < 4; ++j)
      p[base + j] = p[base] + Eigen::Vector3d(0.03 * static_cast<double>(j), 0, 0);
  }
  return p;
}

HandPresent all_present() {
  HandPresent a;
  a.fill(true);
  return a;
}

TEST(PalmFrameTest, PlanarLeftHandGivesFingersXPalmNormalZThumbY) {
  // hand-computed: all triangles lie in z = 0; (1,17,5): (0.055,-0.055,0) x (0.065,0.005,0) =
  // (0,0,+0.00385)
  const auto sut = palm_frame(planar_left_hand(), all_present(), Hand::left);
  ASSERT_TRUE(sut);
  EXPECT_TRUE(sut->isApprox(Eigen::Matrix3d::Identity(), 1e-12)) << *sut;
}

TEST(PalmFrameTest, MirroredRightHandKeepsZOutOfThePalmAndIsStillARotation) {
  HandPoints right = planar_left_hand();
  for (auto& p : right) p.y() = -p.y();  // mirror image: thumb towards -y, palm still facing +z
  const auto sut = palm_frame(right, all_present(), Hand::right);
  ASSERT_TRUE(sut);
  EXPECT_TRUE(sut->isApprox(Eigen::Matrix3d::Identity(), 1e-12))
      << *sut;  // Y towards the little finger
  EXPECT_NEAR(sut->determinant(), 1.0, 1e-12);
  // the same points read as a left hand: the palm normal flips (the paper's sign ambiguity)
  const auto wrong = palm_frame(right, all_present(), Hand::left);
  ASSERT_TRUE(wrong);
  EXPECT_NEAR(wrong->col(2).z(), -1.0, 1e-12);
}

TEST(PalmFrameTest, RotatedNonPlanarHandGivesAnOrthonormalRightHandedFrameThatRotatesWithIt) {
  HandPoints p = planar_left_hand();
  p[1].z() = 0.012;  // thumb out of the palm plane, knuckles curled
  p[2].z() = 0.02;
  p[13].z() = 0.004;
  const auto base = palm_frame(p, all_present(), Hand::left);
  ASSERT_TRUE(base);
  const Eigen::Matrix3d r =
      (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  HandPoints q;
  for (size_t i = 0; i < 21; ++i) q[i] = r * p[i] + Eigen::Vector3d(0.3, -0.2, 2.0);
  const auto sut = palm_frame(q, all_present(), Hand::left);
  ASSERT_TRUE(sut);
  EXPECT_TRUE((sut->transpose() * *sut).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_NEAR(sut->determinant(), 1.0, 1e-12);
  EXPECT_TRUE(sut->isApprox(r * *base, 1e-12));
  EXPECT_GT(base->col(0).x(), 0.99) << "X still points to the fingers";
}

TEST(PalmFrameTest, MissingOrDegenerateKeypointsGiveNoFrame) {
  HandPresent present = all_present();
  present[9] = false;
  EXPECT_FALSE(palm_frame(planar_left_hand(), present, Hand::left));
  present = all_present();
  present[1] = false;  // two triangles lost, two left: still a frame
  EXPECT_TRUE(palm_frame(planar_left_hand(), present, Hand::left));
  present[2] = false;  // three lost
  EXPECT_FALSE(palm_frame(planar_left_hand(), present, Hand::left));
  HandPoints line;
  for (size_t i = 0; i < 21; ++i) line[i] = Eigen::Vector3d(0.01 * static_cast<double>(i), 0, 0);
  EXPECT_FALSE(palm_frame(line, all_present(), Hand::left));
}

PersonCandidate cand(double x, double score) {
  PersonCandidate c;
  c.anchor_m = Eigen::Vector3d(x, 0, 2.5);
  c.centroid_px = Eigen::Vector2d(320 + 200 * x, 240);
  c.score = score;
  return c;
}

TEST(PersonSelectorTest, KeepsTheTrackedPersonWhateverTheOrderAndABystandersConfidence) {
  SelectorConfig cfg;
  cfg.lost_frames = 3;
  PersonSelector sut(cfg);
  auto s = sut.select({cand(-0.5, 10), cand(0.6, 8)});
  ASSERT_TRUE(s.index);
  EXPECT_EQ(*s.index, 0u) << "start: the most confident";
  EXPECT_TRUE(s.acquired);
  const uint32_t id = s.person_id;
  // the tracked person walks right, the bystander becomes more confident and is listed first
  for (int f = 1; f <= 10; ++f) {
    s = sut.select({cand(0.6, 20), cand(-0.5 + 0.03 * f, 9)});
    ASSERT_TRUE(s.index) << f;
    EXPECT_EQ(*s.index, 1u) << "frame " << f;
    EXPECT_EQ(s.person_id, id);
    EXPECT_FALSE(s.acquired);
  }
  // the tracked person leaves: not in view for lost_frames, then the bystander with a new id
  for (int f = 0; f < 3; ++f) {
    s = sut.select({cand(0.6, 20)});
    EXPECT_FALSE(s.index) << "a bystander is not followed at once";
    EXPECT_EQ(s.person_id, id);
  }
  s = sut.select({cand(0.6, 20)});
  ASSERT_TRUE(s.index);
  EXPECT_TRUE(s.acquired);
  EXPECT_NE(s.person_id, id);
}

TEST(PersonSelectorTest, AcquisitionPolicyPicksTheMostConfidentTheNearestOrTheCentralPerson) {
  PersonCandidate far_central = cand(0.0, 10), near_side = cand(0.7, 5);
  near_side.anchor_m = Eigen::Vector3d(0.7, 0, 1.5);
  SelectorConfig cfg;
  EXPECT_EQ(*PersonSelector(cfg).select({near_side, far_central}).index, 1u);
  cfg.acquire = AcquirePolicy::nearest;
  EXPECT_EQ(*PersonSelector(cfg).select({far_central, near_side}).index, 1u);
  cfg.acquire = AcquirePolicy::central;
  EXPECT_EQ(*PersonSelector(cfg).select({near_side, far_central}).index, 1u);
}

TEST(PersonSelectorTest, FallsBackToTheImageCentroidWithoutDepth) {
  PersonSelector sut;
  PersonCandidate a = cand(-0.5, 5), b = cand(0.5, 4);
  ASSERT_EQ(*sut.select({a, b}).index, 0u);
  a.anchor_m.reset();
  b.anchor_m.reset();
  a.centroid_px.x() += 10;
  const auto s = sut.select({b, a});
  ASSERT_TRUE(s.index);
  EXPECT_EQ(*s.index, 1u);
  EXPECT_FALSE(s.acquired);
}

TEST(StampMatcherTest, PairsByStampNotArrivalAndDropsWhatCannotMatch) {
  MatcherConfig cfg;
  cfg.tolerance_ns = 5;
  cfg.max_wait_ns = 1000;
  StampMatcher<int, int> sut(cfg);
  // depth 100, 133, 166 arrive; keypoints of 133 arrive late, then 100 (out of order)
  sut.push_b(100, 1, 0);
  sut.push_b(133, 2, 0);
  sut.push_b(166, 3, 0);
  sut.push_a(133, 20, 0);
  auto m = sut.pop(0);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->first, 20);
  EXPECT_EQ(m->second, 2) << "the depth with the same stamp, not the latest";
  EXPECT_FALSE(sut.pop(0));
  sut.push_a(168, 30, 0);  // within tolerance of 166
  m = sut.pop(0);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->second, 3);
  sut.push_a(200, 40, 0);  // its depth has not come yet: waits
  EXPECT_FALSE(sut.pop(10));
  EXPECT_EQ(sut.pending_a(), 1u);
  sut.push_b(250, 5, 10);  // newer than 200's window: 200 can no longer match
  EXPECT_FALSE(sut.pop(10));
  EXPECT_EQ(sut.counters().dropped_a, 1u);
  sut.push_a(300, 50, 20);
  EXPECT_FALSE(sut.pop(20));
  EXPECT_FALSE(sut.pop(2000)) << "waited longer than max_wait";
  EXPECT_EQ(sut.counters().dropped_a, 2u);
  EXPECT_EQ(sut.counters().matched, 2u);
  EXPECT_GE(sut.counters().dropped_b, 1u) << "depth 100 was never used";
}

// ---- the estimator end to end on synthetic input ----

struct Scene {
  Intrinsics k;
  msg::DepthImage depth;
  Scene(double z = 2.0) {
    k.fx = k.fy = 500;
    k.cx = 319.5;
    k.cy = 239.5;
    depth = depth_image(
        640, 480, [z](int, int) { return z; }, k);
  }
};

msg::Person2D person_at(float x0, float conf) {
  msg::Person2D p;
  p.person_id(-1);
  p.body().resize(25);
  for (size_t i = 0; i < 25; ++i)
    p.body()[i] = kp(x0 + static_cast<float>(i % 5) * 8, 100 + static_cast<float>(i) * 10, conf);
  return p;
}

msg::Keypoints2D keypoints(std::vector<msg::Person2D> people, int64_t stamp,
                           const char* model = "BODY_25") {
  msg::Keypoints2D m;
  m.header().source_stamp_ns(stamp);
  m.image_width(640);
  m.image_height(480);
  m.body_model(model);
  m.people(std::move(people));
  return m;
}

EstimatorConfig exact_config() {
  EstimatorConfig c;
  c.joint_depth_offset_scale = 0;  // the surface point: exact deprojection
  return c;
}

TEST(PoseEstimatorTest, DeprojectsEachKeypointAndPublishesAbsentOnesAsAbsent) {
  Scene scene;
  PoseEstimator sut(exact_config());
  auto p = person_at(300, 0.8f);
  p.body()[4] = kp(310, 150, 0.1f);  // low confidence
  p.body()[7] = kp(0, 0, 0);         // not detected (OpenPose 0,0,0)
  msg::Skeleton out;
  ASSERT_TRUE(sut.estimate(keypoints({p}, 1234), scene.depth, out));
  EXPECT_EQ(out.header().source_stamp_ns(), 1234);
  EXPECT_EQ(out.header().frame_id(), "camera");
  EXPECT_EQ(out.joint_set(), "BODY_25");
  EXPECT_EQ(out.persons_in_view(), 1u);
  ASSERT_EQ(out.joints().size(), 25u);
  for (size_t i = 0; i < 25; ++i) {
    const auto& j = out.joints()[i];
    EXPECT_EQ(j.id(), i);
    if (i == 4 || i == 7) {
      EXPECT_FALSE(j.present()) << i;
      EXPECT_EQ(j.position().x(), 0.0) << "no guessed position";
      continue;
    }
    ASSERT_TRUE(j.present()) << i;
    const Eigen::Vector3d want = deproject(scene.k, p.body()[i].x(), p.body()[i].y(), 2.0);
    EXPECT_NEAR(j.position().x(), want.x(), 1e-9);
    EXPECT_NEAR(j.position().y(), want.y(), 1e-9);
    EXPECT_NEAR(j.position().z(), 2.0, 1e-9);
  }
}

TEST(PoseEstimatorTest, SurfaceOffsetMovesTheJointAlongTheViewingRay) {
  Scene scene;
  PoseEstimator sut;  // default: anthropometric offsets
  auto p = person_at(300, 0.8f);
  msg::Skeleton out;
  ASSERT_TRUE(sut.estimate(keypoints({p}, 1), scene.depth, out));
  const auto& j = out.joints()[8];  // MidHip: 9 cm behind the skin
  const Eigen::Vector3d surface = deproject(scene.k, p.body()[8].x(), p.body()[8].y(), 2.0);
  const Eigen::Vector3d got(j.position().x(), j.position().y(), j.position().z());
  EXPECT_NEAR((got - surface).norm(), kBody25SurfaceOffsetM[8], 1e-9);
  EXPECT_NEAR(got.normalized().dot(surface.normalized()), 1.0, 1e-12);
}

TEST(PoseEstimatorTest, OperatorFrameOutputGoesThroughTheExtrinsic) {
  Scene scene;
  EstimatorConfig cfg = exact_config();
  cfg.output_operator_frame = true;
  cfg.camera_in_operator = *look_at(Eigen::Vector3d(2.5, 0, 1), Eigen::Vector3d(0, 0, 1));
  PoseEstimator sut(cfg);
  auto p = person_at(300, 0.8f);
  p.body()[1] = kp(319.5f, 239.5f, 0.9f);  // on the optical axis
  msg::Skeleton out;
  ASSERT_TRUE(sut.estimate(keypoints({p}, 1), scene.depth, out));
  EXPECT_EQ(out.header().frame_id(), "operator");
  const auto& j = out.joints()[1];
  EXPECT_NEAR(j.position().x(), 0.5, 1e-9);  // 2 m from a camera at x = 2.5 looking along -x
  EXPECT_NEAR(j.position().y(), 0.0, 1e-9);
  EXPECT_NEAR(j.position().z(), 1.0, 1e-9);
}

TEST(PoseEstimatorTest, Coco18IsConvertedToBody25WithMidHipFromTheHips) {
  Scene scene;
  PoseEstimator sut(exact_config());
  msg::Person2D p;
  p.body().resize(18);
  for (size_t i = 0; i < 18; ++i)
    p.body()[i] = kp(300 + static_cast<float>(i), 100 + 10 * static_cast<float>(i), 0.7f);
  msg::Skeleton out;
  ASSERT_TRUE(sut.estimate(keypoints({p}, 1, "COCO_18"), scene.depth, out));
  ASSERT_EQ(out.joints().size(), 25u);
  EXPECT_EQ(out.joint_set(), "BODY_25");
  // COCO 8 (RHip) -> BODY_25 9, COCO 11 (LHip) -> 12, MidHip = their mean
  const Eigen::Vector3d rhip = deproject(scene.k, 308, 180, 2.0),
                        lhip = deproject(scene.k, 311, 210, 2.0);
  EXPECT_NEAR(out.joints()[9].position().y(), rhip.y(), 1e-9);
  EXPECT_NEAR(out.joints()[12].position().y(), lhip.y(), 1e-9);
  ASSERT_TRUE(out.joints()[8].present());
  EXPECT_NEAR(out.joints()[8].position().y(), 0.5 * (rhip.y() + lhip.y()), 1e-9);
  for (size_t i = 19; i < 25; ++i)
    EXPECT_FALSE(out.joints()[i].present()) << "COCO has no feet: " << i;
  EXPECT_FALSE(sut.estimate(keypoints({p}, 2, "MPI_15"), scene.depth, out));
}

TEST(PoseEstimatorTest, TwoPeopleSwappingPlacesInTheArrayKeepOneTrackedPerson) {
  Scene scene;
  PoseEstimator sut(exact_config());
  msg::Skeleton out;
  ASSERT_TRUE(sut.estimate(keypoints({person_at(100, 0.9f), person_at(450, 0.6f)}, 1'000'000),
                           scene.depth, out));
  const uint32_t id = out.person_id();
  EXPECT_EQ(out.persons_in_view(), 2u);
  const double x_tracked = out.joints()[1].position().x();
  EXPECT_LT(x_tracked, 0) << "started on the most confident (left) person";
  for (int f = 1; f < 6; ++f) {
    // order swapped and the other person now more confident: still the same one
    ASSERT_TRUE(sut.estimate(
        keypoints({person_at(450, 0.95f), person_at(100 + 2.0f * static_cast<float>(f), 0.6f)},
                  1'000'000 + f * 33'000'000),
        scene.depth, out));
    EXPECT_EQ(out.person_id(), id);
    EXPECT_LT(out.joints()[1].position().x(), 0) << "frame " << f;
    EXPECT_EQ(out.persons_in_view(), 2u);
  }
  // nobody: every joint absent, persons_in_view 0
  ASSERT_TRUE(sut.estimate(keypoints({}, 300'000'000), scene.depth, out));
  EXPECT_EQ(out.persons_in_view(), 0u);
  for (const auto& j : out.joints()) EXPECT_FALSE(j.present());
}

TEST(PoseEstimatorTest, AJumpIsRejectedThenAcceptedAfterConsecutiveFrames) {
  Scene scene;
  EstimatorConfig cfg = exact_config();
  cfg.jump_reacquire_frames = 3;
  PoseEstimator sut(cfg);
  msg::Skeleton out;
  auto p = person_at(300, 0.9f);
  int64_t t = 0;
  ASSERT_TRUE(sut.estimate(keypoints({p}, t), scene.depth, out));
  p.body()[4] = kp(600, 150, 0.9f);  // the right wrist jumps 1.2 m in one 33 ms frame
  for (int f = 1; f <= 3; ++f) {
    t += 33'000'000;
    ASSERT_TRUE(sut.estimate(keypoints({p}, t), scene.depth, out));
    EXPECT_EQ(out.joints()[4].present(), f == 3) << "frame " << f;
    EXPECT_TRUE(out.joints()[3].present());
  }
  EXPECT_EQ(sut.stats().jumps_rejected, 2u);
}

TEST(PoseEstimatorTest, AKeypointOnTheBackgroundIsGatedNotPublished) {
  Intrinsics k;
  k.fx = k.fy = 500;
  // the person at 2 m in the left half, the wall at 4.5 m on the right
  auto depth = depth_image(
      640, 480, [](int x, int) { return x < 500 ? 2.0 : 4.5; }, k);
  PoseEstimator sut(exact_config());
  auto p = person_at(300, 0.9f);
  p.body()[7] = kp(560, 200, 0.9f);  // a misdetected wrist on the wall
  msg::Skeleton out;
  ASSERT_TRUE(sut.estimate(keypoints({p}, 1), depth, out));
  EXPECT_FALSE(out.joints()[7].present());
  EXPECT_TRUE(out.joints()[6].present());
  EXPECT_EQ(sut.stats().depth_gated, 1u);
}

TEST(PoseEstimatorTest, HandKeypointsGiveAPalmFrameAtTheWrist) {
  // a flat left hand, fingers up (image -y), thumb to the image right: the camera sees its back
  Scene scene(1.5);
  PoseEstimator sut(exact_config());
  auto p = person_at(300, 0.9f);
  const HandPoints h = planar_left_hand();
  p.left_hand().resize(21);
  for (size_t i = 0; i < 21; ++i) {
    // hand x (fingers) -> image up, hand y (thumb) -> image right, 0.1 m = 33 px at 1.5 m
    p.left_hand()[i] = kp(static_cast<float>(400 + h[i].y() * 333),
                          static_cast<float>(300 - h[i].x() * 333), 0.8f);
  }
  msg::Skeleton out;
  ASSERT_TRUE(sut.estimate(keypoints({p}, 1), scene.depth, out));
  ASSERT_TRUE(out.left_hand_valid());
  EXPECT_FALSE(out.right_hand_valid()) << "no right hand keypoints";
  const auto& o = out.left_hand().orientation();
  const Eigen::Matrix3d r = Eigen::Quaterniond(o.w(), o.x(), o.y(), o.z()).toRotationMatrix();
  EXPECT_GT(r.col(0).dot(Eigen::Vector3d(0, -1, 0)), 0.999) << "X: fingers, image up";
  EXPECT_GT(r.col(1).dot(Eigen::Vector3d(1, 0, 0)), 0.999) << "Y: thumb side";
  // a left palm facing the camera would have its thumb on the image left: this palm faces away
  EXPECT_GT(r.col(2).dot(Eigen::Vector3d(0, 0, 1)), 0.999)
      << "Z: out of the palm, away from the camera";
  const Eigen::Vector3d wrist = deproject(scene.k, 400, 300, 1.5);
  EXPECT_NEAR(out.left_hand().position().x(), wrist.x(), 1e-6);
  EXPECT_NEAR(out.left_hand().position().z(), 1.5, 1e-6);
}

}  // namespace
}  // namespace mimic::pose_estimator
