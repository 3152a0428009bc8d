// The RGB-D path with real processes: virtual_rgbd (or rgbd_gateway replaying files) ->
// pose_estimator -> a probe participant reading operator/skeleton. Checks that skeletons carry
// the source stamp of the frame they were computed from, that one person is tracked while two are
// in view, and that the 3D joints match the ground truth.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "domain.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/motion/bvh.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/pose_estimator/virtual_camera.hpp"
#include "mimic/rgbd_gateway/frame_files.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic {
namespace {

using std::chrono::milliseconds;

// the probe keeps more history than the profiles (a descheduled probe must not lose samples);
// history depth is local to the reader and does not change matching
dds::Qos deep(dds::Qos q) {
  q.depth = 32;
  return q;
}

std::vector<std::string> common_args() {
  return {"--set", "dds.domain_id=" + std::to_string(test::domain_for()),
          "--set", test::namespace_arg(),
          "--set", "health_period_s=0.2"};
}

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& extra) {
  auto c = common_args();
  a.insert(a.end(), c.begin(), c.end());
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

Eigen::Vector3d pos(const msg::Joint3D& j) {
  return {j.position().x(), j.position().y(), j.position().z()};
}

class PoseProcessTest : public testing::Test {
 protected:
  void SetUp() override {
    dds::DdsConfig cfg;
    cfg.domain_id = test::domain_for();
    cfg.topic_namespace = test::topic_namespace();
    auto p = dds::Participant::create(cfg, "probe");
    ASSERT_TRUE(p) << p.error().message;
    probe_ = *p;
    skeleton_ = probe_->reader<msg::Skeleton>("operator/skeleton", deep(dds::Qos::sensor_stream()));
    truth_ =
        probe_->reader<msg::Skeleton>("operator/skeleton_truth", deep(dds::Qos::sensor_stream()));
    keypoints_ =
        probe_->reader<msg::Keypoints2D>("operator/keypoints_2d", deep(dds::Qos::sensor_stream()));
  }
  template <class Pred>
  bool collect_until(Pred pred, milliseconds timeout) {
    const int64_t deadline = mono_now_ns() + timeout.count() * 1'000'000;
    while (!pred()) {
      if (mono_now_ns() > deadline) return false;
      skeleton_->wait(milliseconds(20));
      for (auto& s : skeleton_->take_all()) skeletons_.push_back(std::move(s));
      for (auto& t : truth_->take_all()) truths_[t.header().source_stamp_ns()] = std::move(t);
      for (auto& k : keypoints_->take_all())
        keypoint_stamps_[k.header().source_stamp_ns()] = std::move(k);
      if (depth_) depth_->take_all();
    }
    return true;
  }
  std::shared_ptr<dds::Participant> probe_;
  std::unique_ptr<dds::Reader<msg::Skeleton>> skeleton_, truth_;
  std::unique_ptr<dds::Reader<msg::Keypoints2D>> keypoints_;
  std::unique_ptr<dds::Reader<msg::DepthImage>>
      depth_;  // only where a test needs a second depth reader
  std::vector<msg::Skeleton> skeletons_;
  std::map<int64_t, msg::Skeleton> truths_;
  std::map<int64_t, msg::Keypoints2D> keypoint_stamps_;
};

TEST_F(PoseProcessTest, VirtualRgbdThroughPoseEstimatorTracksTheOperatorWithTheFramesSourceStamps) {
  // the estimator first, so no frame is published before it listens. A skeleton needs the depth
  // frame (640x480, best effort, newest wins) still there when the estimator takes the keypoints:
  // the camera runs at 5 Hz, which a slowed machine (sanitizers, a parallel test) keeps up with,
  // and the probe does not read depth (it would double the camera's largest writes)
  test::Process estimator(with({POSE_ESTIMATOR_EXE}, {"--set", "output_frame=operator", "--set",
                                                      "track_acquire=nearest"}),
                          {}, true);
  test::Process camera(
      with({VIRTUAL_RGBD_EXE},
           {"--set", "rate_hz=5", "--set", "bystander=true", "--set", "noise.depth=true", "--set",
            "noise.keypoint_hole_probability=0.2", "--set", "noise.dropout_probability=0.02",
            "--set", "noise.keypoint_px=1"}),
      {}, true);
  ASSERT_TRUE(estimator.started() && camera.started());
  ASSERT_TRUE(collect_until([&] { return skeletons_.size() >= 30; }, milliseconds(60000)))
      << skeletons_.size() << " skeletons\n--- estimator\n"
      << estimator.output() << "\n--- camera\n"
      << camera.output();
  // the truth of the newest skeleton (written by the camera before its frame was estimated)
  collect_until([&] { return truths_.count(skeletons_.back().header().source_stamp_ns()) > 0; },
                milliseconds(3000));

  std::set<uint32_t> ids;
  size_t matched = 0, checked_joints = 0;
  double err_sum = 0;
  for (const auto& s : skeletons_) {
    ids.insert(s.person_id());
    EXPECT_EQ(s.persons_in_view(), 2u) << "operator and bystander";
    EXPECT_EQ(s.header().frame_id(), "operator");
    EXPECT_EQ(s.joint_set(), "BODY_25");
    const auto t = truths_.find(s.header().source_stamp_ns());
    if (t == truths_.end()) continue;  // best effort: that truth sample was lost
    ++matched;
    for (size_t i = 0; i < 25; ++i) {
      if (!s.joints()[i].present()) continue;
      EXPECT_GT(t->second.joints()[i].confidence(), 0.5f)
          << "joint " << i << " present but the camera cannot see it";
      err_sum += (pos(s.joints()[i]) - pos(t->second.joints()[i])).norm();
      ++checked_joints;
    }
  }
  EXPECT_EQ(ids.size(), 1u) << "one tracked person, no switch to the bystander";
  EXPECT_GE(matched, skeletons_.size() * 9 / 10) << "skeleton stamps are the frames' source stamps";
  ASSERT_GT(checked_joints, 300u);
  const double mean_mm = 1000 * err_sum / static_cast<double>(checked_joints);
  RecordProperty("process_mean_error_mm", std::to_string(mean_mm));
  EXPECT_LT(mean_mm, 50.0) << "the tracked person is the operator, measured in the operator frame";

  camera.signal(SIGTERM);
  estimator.signal(SIGTERM);
  EXPECT_EQ(camera.wait(milliseconds(5000)), std::optional<int>(0));
  EXPECT_EQ(estimator.wait(milliseconds(5000)), std::optional<int>(0));
}

std::string flat(const std::vector<msg::Keypoint2D>& k) {
  std::string s = "[";
  for (size_t i = 0; i < k.size(); ++i) {
    s += (i ? "," : "") + std::to_string(k[i].x()) + "," + std::to_string(k[i].y()) + "," +
         std::to_string(k[i].confidence());
  }
  return s + "]";
}

TEST_F(PoseProcessTest, RgbdGatewayReplayThroughPoseEstimatorPropagatesTheStampsUnchanged) {
  // an OpenPose --write_json directory and a 16-bit PNG depth sequence, rendered from CMU motion
  const std::string dir = testing::TempDir() + "/pose_replay_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir + "/json");
  std::filesystem::create_directories(dir + "/depth");
  auto bvh = motion::Bvh::load("/usr/share/assimp/models/BVH/01_01.bvh");
  ASSERT_TRUE(bvh) << bvh.error().message;
  pose_estimator::VirtualCameraConfig vc;
  vc.camera_in_operator =
      *pose_estimator::look_at(Eigen::Vector3d(2.5, 0, 1), Eigen::Vector3d(0, 0, 1));
  vc.depth_noise = true;
  pose_estimator::VirtualCamera cam(vc);
  const int n = 24;
  std::vector<pose_estimator::BodyKeypoints> truth_camera;
  for (int i = 0; i < n; ++i) {
    auto body = pose_estimator::body_keypoints(*bvh, bvh->pose(static_cast<size_t>(8 * i)), true);
    ASSERT_TRUE(body);
    pose_estimator::VirtualFrame f;
    cam.render({*body}, 0, f);
    truth_camera.push_back(f.truth_camera);
    char name[64];
    std::snprintf(name, sizeof name, "/json/cam_%012d_keypoints.json", i);
    const auto& p = f.keypoints.people()[0];
    std::ofstream(dir + name)
        << "{\"version\":1.3,\"people\":[{\"person_id\":[-1],\"pose_keypoints_2d\":"
        << flat(p.body())
        << ",\"face_keypoints_2d\":[],\"hand_left_keypoints_2d\":" << flat(p.left_hand())
        << ",\"hand_right_keypoints_2d\":" << flat(p.right_hand()) << "}]}";
    std::snprintf(name, sizeof name, "/depth/depth_%06d.png", i);
    ASSERT_TRUE(rgbd_gateway::write_depth_png(dir + name, f.depth));
  }

  // 5 Hz: depth is newest-wins, and a sanitizer-slowed estimator that took 15 Hz frames lost most
  // of them before their keypoints arrived (3 of 24 skeletons in 60 s under ASan)
  depth_ = probe_->reader<msg::DepthImage>("operator/depth",
                                           deep(dds::Qos::video()));  // wait_readers=2 counts it
  test::Process estimator(with({POSE_ESTIMATOR_EXE}, {}), {}, true);
  test::Process gateway(with({RGBD_GATEWAY_EXE}, {"--set", "openpose_dir=" + dir + "/json", "--set",
                                                  "depth_dir=" + dir + "/depth", "--set",
                                                  "intrinsics.fx=525", "--set", "intrinsics.fy=525",
                                                  "--set", "rate_hz=5", "--set", "wait_readers=2"}),
                        {}, true);
  ASSERT_TRUE(estimator.started() && gateway.started());
  ASSERT_TRUE(collect_until([&] { return skeletons_.size() >= static_cast<size_t>(n) * 8 / 10; },
                            milliseconds(60000)))
      << skeletons_.size() << " skeletons\n--- estimator\n"
      << estimator.output() << "\n--- gateway\n"
      << gateway.output();
  EXPECT_EQ(gateway.wait(milliseconds(10000)), std::optional<int>(0)) << gateway.output();
  collect_until([] { return false; }, milliseconds(300));

  std::set<uint32_t> ids;
  size_t checked = 0, with_keypoints = 0;
  double err_sum = 0;
  for (const auto& s : skeletons_) {
    ids.insert(s.person_id());
    EXPECT_EQ(s.persons_in_view(), 1u);
    EXPECT_EQ(s.header().frame_id(), "camera");
    const auto k = keypoint_stamps_.find(s.header().source_stamp_ns());
    if (k == keypoint_stamps_.end()) continue;  // best effort: the probe lost that keypoints sample
    ++with_keypoints;
    // which frame: the one whose detected keypoints are these projections
    int frame = -1;
    for (int i = 0; i < n && frame < 0; ++i) {
      bool all = true;
      for (size_t j = 0; j < 25 && all; ++j) {
        const auto& q = k->second.people()[0].body()[j];
        if (q.confidence() <= 0) continue;
        const auto uv =
            pose_estimator::project(vc.intrinsics, truth_camera[static_cast<size_t>(i)].body[j]);
        all = uv && std::abs(uv->x() - q.x()) < 0.01 && std::abs(uv->y() - q.y()) < 0.01;
      }
      if (all) frame = i;
    }
    ASSERT_GE(frame, 0);
    for (size_t j = 0; j < 25; ++j) {
      if (!s.joints()[j].present()) continue;
      err_sum += (pos(s.joints()[j]) - truth_camera[static_cast<size_t>(frame)].body[j]).norm();
      ++checked;
    }
  }
  EXPECT_GE(with_keypoints, skeletons_.size() * 9 / 10)
      << "skeleton stamps are the keypoints frames' stamps";
  EXPECT_EQ(ids.size(), 1u);
  ASSERT_GT(checked, 200u);
  EXPECT_LT(1000 * err_sum / static_cast<double>(checked), 50.0);
  estimator.signal(SIGTERM);
  EXPECT_EQ(estimator.wait(milliseconds(5000)), std::optional<int>(0));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mimic
