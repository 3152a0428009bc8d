// rgbd_gateway as a real process, observed by a probe participant: replay of OpenPose JSON + 16-bit
// PNG files written here (broken ones included), live following of a directory, exit codes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "domain.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"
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

std::string body_json(int n, double x0) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? "," : "") + std::to_string(x0 + i) + ",100," + "0.9";
  return s + "]";
}

// frame i: people whose first keypoint is at x = 10 i (+ 1000 for the second person)
std::string openpose_file(int i, int people, int body_n = 25) {
  std::string s = "{\"version\":1.3,\"people\":[";
  for (int p = 0; p < people; ++p) {
    s += std::string(p ? "," : "") +
         "{\"person_id\":[-1],\"pose_keypoints_2d\":" + body_json(body_n, 10.0 * i + 1000 * p) +
         ",\"hand_left_keypoints_2d\":[],\"hand_right_keypoints_2d\":[]}";
  }
  return s + "]}";
}

class GatewayProcessTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::TempDir() + "/gw_" + std::to_string(getpid()) + "_" +
           testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_ + "/json");
    std::filesystem::create_directories(dir_ + "/depth");
    dds::DdsConfig cfg;
    cfg.domain_id = test::domain_for();
    cfg.topic_namespace = test::topic_namespace();
    auto p = dds::Participant::create(cfg, "probe");
    ASSERT_TRUE(p) << p.error().message;
    probe_ = *p;
    keypoints_ =
        probe_->reader<msg::Keypoints2D>("operator/keypoints_2d", deep(dds::Qos::sensor_stream()));
    depth_ = probe_->reader<msg::DepthImage>("operator/depth", deep(dds::Qos::video()));
    health_ = probe_->reader<msg::Health>("mimic/health", dds::Qos::state_latched());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // written whole and renamed into place, as a producer that cares would
  void write_json(int i, const std::string& text) {
    const std::string tmp = dir_ + "/tmp.json";
    std::ofstream(tmp) << text;
    std::filesystem::rename(tmp, dir_ + "/json/cam_" +
                                     std::string(12 - std::to_string(i).size(), '0') +
                                     std::to_string(i) + "_keypoints.json");
  }
  void write_png(int i, uint16_t mm) {
    const std::string tmp = dir_ + "/tmp.png";
    ASSERT_TRUE(cv::imwrite(tmp, cv::Mat(48, 64, CV_16UC1, cv::Scalar(mm))));
    std::filesystem::rename(tmp, dir_ + "/depth/depth_" + std::to_string(i) + ".png");
  }
  std::vector<std::string> gateway(const std::string& mode, std::vector<std::string> extra = {}) {
    std::vector<std::string> a{RGBD_GATEWAY_EXE,
                               "--set",
                               "dds.domain_id=" + std::to_string(test::domain_for()),
                               "--set",
                               test::namespace_arg(),
                               "--set",
                               "health_period_s=0.1",
                               "--set",
                               "openpose_dir=" + dir_ + "/json",
                               "--set",
                               "depth_dir=" + dir_ + "/depth",
                               "--set",
                               "intrinsics.width=64",
                               "--set",
                               "intrinsics.height=48",
                               "--set",
                               "intrinsics.fx=60",
                               "--set",
                               "mode=" + mode};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  // Takes samples until pred() or the timeout.
  template <class Pred>
  bool collect_until(Pred pred, milliseconds timeout) {
    const int64_t deadline = mono_now_ns() + timeout.count() * 1'000'000;
    while (!pred()) {
      if (mono_now_ns() > deadline) return false;
      keypoints_->wait(milliseconds(20));
      for (auto& k : keypoints_->take_all()) kps_.push_back(std::move(k));
      msg::DepthImage d;
      while (depth_->take_next(d)) {
        const int mm = d.data().size() >= 2 ? (d.data()[0] | (d.data()[1] << 8)) : -1;
        depth_by_stamp_[d.header().source_stamp_ns()] = mm;
      }
      for (auto& h : health_->take_all()) {
        if (h.node_name() == "rgbd_gateway") last_health_ = h;
      }
    }
    return true;
  }
  uint64_t counter(const std::string& name) const {
    if (!last_health_) return 0;
    for (const auto& c : last_health_->counters()) {
      if (c.name() == name) return c.value();
    }
    return 0;
  }

  std::string dir_;
  std::shared_ptr<dds::Participant> probe_;
  std::unique_ptr<dds::Reader<msg::Keypoints2D>> keypoints_;
  std::unique_ptr<dds::Reader<msg::DepthImage>> depth_;
  std::unique_ptr<dds::Reader<msg::Health>> health_;
  std::vector<msg::Keypoints2D> kps_;
  std::map<int64_t, int> depth_by_stamp_;  // source stamp -> first pixel (mm)
  std::optional<msg::Health> last_health_;
};

TEST_F(GatewayProcessTest,
       ReplayPublishesEveryFrameWithOneStampForKeypointsAndDepthAndSkipsBrokenFiles) {
  // frames 0..5: one person, nobody, two people, broken JSON, COCO-18, one person; PNG 4 is broken
  write_json(0, openpose_file(0, 1));
  write_json(1, openpose_file(1, 0));
  write_json(2, openpose_file(2, 2));
  write_json(3, openpose_file(3, 1).substr(0, 40));
  write_json(4, openpose_file(4, 1, 18));
  write_json(5, openpose_file(5, 1));
  for (int i = 0; i < 6; ++i) {
    if (i == 4) {
      std::ofstream(dir_ + "/depth/depth_4.png") << "\x89PNG\r\n\x1a\n broken";
    } else {
      write_png(i, static_cast<uint16_t>(1000 + i));
    }
  }
  // stays up after the last frame so its health counters can be read (the exit is tested below)
  test::Process sut(gateway("replay", {"--set", "rate_hz=20", "--set", "wait_readers=1", "--set",
                                       "exit_at_end=false"}),
                    {}, true);
  ASSERT_TRUE(sut.started());
  ASSERT_TRUE(collect_until([&] { return kps_.size() >= 5 && depth_by_stamp_.size() >= 5; },
                            milliseconds(20000)))
      << "keypoints " << kps_.size() << ", depth " << depth_by_stamp_.size() << "\n"
      << sut.output();
  ASSERT_TRUE(collect_until(
      [&] { return counter("keypoints_published") >= 5 && counter("depth_published") >= 5; },
      milliseconds(10000)));
  collect_until([] { return false; }, milliseconds(200));  // nothing more comes
  sut.signal(SIGTERM);
  EXPECT_EQ(sut.wait(milliseconds(5000)), std::optional<int>(0));

  ASSERT_EQ(kps_.size(), 5u);
  std::vector<int> frames_seen;
  for (const auto& k : kps_) {
    EXPECT_EQ(k.image_width(), 64u);
    EXPECT_EQ(k.header().frame_id(), "camera");
    const auto d = depth_by_stamp_.find(k.header().source_stamp_ns());
    int frame = -1;
    if (!k.people().empty()) frame = static_cast<int>(k.people()[0].body()[0].x()) / 10;
    if (frame == 4) {
      EXPECT_EQ(d, depth_by_stamp_.end()) << "frame 4 has no (valid) depth";
    } else {
      ASSERT_NE(d, depth_by_stamp_.end()) << "keypoints without the depth of the same stamp";
      const int want = frame >= 0 ? frame : 1;  // the frame without people is frame 1
      EXPECT_EQ(d->second - 1000, want) << "paired with another frame's depth";
    }
    frames_seen.push_back(k.people().empty() ? 1 : frame);
    if (frame == 2) {
      ASSERT_EQ(k.people().size(), 2u);
      EXPECT_EQ(k.body_model(), "BODY_25");
    }
    if (frame == 4) {
      EXPECT_EQ(k.body_model(), "COCO_18");
      EXPECT_EQ(k.people()[0].body().size(), 18u);
    }
  }
  EXPECT_EQ(frames_seen, (std::vector<int>{0, 1, 2, 4, 5}))
      << "in frame order, broken frame 3 skipped";
  EXPECT_EQ(depth_by_stamp_.size(), 5u);
  ASSERT_TRUE(last_health_);
  EXPECT_EQ(counter("json_broken"), 1u);
  EXPECT_EQ(counter("depth_broken"), 1u);
  EXPECT_EQ(counter("keypoints_published"), 5u);
  EXPECT_EQ(counter("depth_published"), 5u);
  EXPECT_EQ(counter("frames_without_people"), 1u);
  EXPECT_EQ(last_health_->status(), msg::STATUS_DEGRADED);
  EXPECT_NE(last_health_->last_error().find("depth_4.png"), std::string::npos)
      << last_health_->last_error();
}

TEST_F(GatewayProcessTest, FollowPublishesFilesAsTheyAppearAndSurvivesABrokenOne) {
  write_json(0, openpose_file(0, 1));  // present before start: not replayed
  test::Process sut(gateway("follow", {"--set", "settle_ms=200"}), {}, true);
  ASSERT_TRUE(sut.started());
  ASSERT_TRUE(
      collect_until([&] { return last_health_ && last_health_->state() == msg::LIFECYCLE_ACTIVE; },
                    milliseconds(15000)))
      << sut.output();
  const int64_t deadline = mono_now_ns() + 10'000'000'000LL;
  while (keypoints_->matched_writers() == 0 && mono_now_ns() < deadline)
    keypoints_->wait(milliseconds(20));
  ASSERT_GT(keypoints_->matched_writers(), 0u);

  write_png(1, 1001);
  write_json(1, openpose_file(1, 1));
  ASSERT_TRUE(
      collect_until([&] { return !kps_.empty() && !depth_by_stamp_.empty(); }, milliseconds(10000)))
      << sut.output();
  ASSERT_EQ(kps_.size(), 1u);
  EXPECT_EQ(kps_[0].people()[0].body()[0].x(), 10.0f) << "frame 1, not the old frame 0";
  ASSERT_EQ(depth_by_stamp_.count(kps_[0].header().source_stamp_ns()), 1u)
      << "same stamp as its depth";
  EXPECT_EQ(depth_by_stamp_[kps_[0].header().source_stamp_ns()], 1001);
  EXPECT_NEAR(static_cast<double>(kps_[0].header().source_stamp_ns()),
              static_cast<double>(wall_now_ns()), 10e9);

  write_json(2, "{\"people\": [ garbage");
  ASSERT_TRUE(collect_until([&] { return counter("json_broken") >= 1; }, milliseconds(10000)))
      << sut.output();
  write_png(3, 1003);
  write_json(3, openpose_file(3, 2));
  ASSERT_TRUE(collect_until([&] { return kps_.size() >= 2 && depth_by_stamp_.size() >= 2; },
                            milliseconds(10000)))
      << sut.output();
  EXPECT_EQ(kps_[1].people().size(), 2u);
  EXPECT_EQ(depth_by_stamp_[kps_[1].header().source_stamp_ns()], 1003);
  sut.signal(SIGTERM);
  EXPECT_EQ(sut.wait(milliseconds(5000)), std::optional<int>(0));
}

TEST_F(GatewayProcessTest, ReplayWithoutLoopExitsWithZeroAfterTheLastFrame) {
  for (int i = 0; i < 3; ++i) write_json(i, openpose_file(i, 1));
  test::Process sut(gateway("replay", {"--set", "rate_hz=50", "--set", "depth_source=none"}), {},
                    true);
  EXPECT_EQ(sut.wait(milliseconds(20000)), std::optional<int>(0)) << sut.output();
}

TEST_F(GatewayProcessTest, OpenNi2WithoutADeviceIsAStartFailure) {
  // built with OpenNI2: "no devices found"; built without: says so. Either way exit 3, never a
  // hang. OpenNI2 2.2's driver plugins leak a few KB each and are unloaded before LeakSanitizer
  // runs, so their allocations cannot be attributed or suppressed by name: leak checking is off for
  // this one child (harmless in builds without sanitizers). Every other rgbd_gateway run keeps it.
  test::Process sut(gateway("follow", {"--set", "depth_source=openni2"}),
                    {"ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:new_delete_type_mismatch=0"},
                    true);
  EXPECT_EQ(sut.wait(milliseconds(20000)), std::optional<int>(3)) << sut.output();
  EXPECT_NE(sut.output().find("openni2"), std::string::npos) << sut.output();
}

TEST_F(GatewayProcessTest, MissingOrUnreadableInputsAreConfigAndStartErrors) {
  test::Process no_dir(
      {RGBD_GATEWAY_EXE, "--set", "dds.domain_id=" + std::to_string(test::domain_for()), "--set",
       "depth_source=none"},
      {}, true);
  EXPECT_EQ(no_dir.wait(milliseconds(10000)), std::optional<int>(2)) << no_dir.output();
  EXPECT_NE(no_dir.output().find("openpose_dir"), std::string::npos);
  test::Process empty(gateway("replay"), {}, true);
  EXPECT_EQ(empty.wait(milliseconds(10000)), std::optional<int>(3)) << empty.output();
  test::Process no_fx(
      {RGBD_GATEWAY_EXE, "--set", "dds.domain_id=" + std::to_string(test::domain_for()), "--set",
       "openpose_dir=" + dir_ + "/json", "--set", "depth_dir=" + dir_ + "/depth"},
      {}, true);
  EXPECT_EQ(no_fx.wait(milliseconds(10000)), std::optional<int>(2)) << no_fx.output();
}

}  // namespace
}  // namespace mimic
