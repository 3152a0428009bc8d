// rgbd_gateway logic: the OpenPose JSON parser on files written here from the documented format
// (BODY_25 + hands, COCO-18, several people, no people, broken files), 16-bit PNG depth, and the
// directory follower.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "mimic/rgbd_gateway/frame_files.hpp"
#include "mimic/rgbd_gateway/openpose_json.hpp"

namespace mimic::rgbd_gateway {
namespace {

// n keypoints as an OpenPose flat array: x = base + i, y = 2 * (base + i), c = conf (0,0,0 for
// `missing`)
std::string triples(int n, double base, double conf, int missing = -1) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) {
    if (i) s += ",";
    if (i == missing) {
      s += "0,0,0";
    } else {
      s += std::to_string(base + i) + "," + std::to_string(2 * (base + i)) + "," +
           std::to_string(conf);
    }
  }
  return s + "]";
}

std::string person(int body_n, double base, const std::string& extra = "") {
  return "{\"person_id\":[-1],\"pose_keypoints_2d\":" + triples(body_n, base, 0.8, 4) +
         ",\"face_keypoints_2d\":" + triples(70, 0, 0.5) +
         ",\"hand_left_keypoints_2d\":" + triples(21, base + 100, 0.6) +
         ",\"hand_right_keypoints_2d\":" + triples(21, base + 200, 0.7) +
         ",\"pose_keypoints_3d\":[],\"face_keypoints_3d\":[],\"hand_left_keypoints_3d\":[],\"hand_"
         "right_keypoints_3d\":[]" +
         extra + "}";
}

std::string frame(const std::vector<std::string>& people) {
  std::string s = "{\"version\":1.3,\"people\":[";
  for (size_t i = 0; i < people.size(); ++i) s += (i ? "," : "") + people[i];
  return s + "]}";
}

TEST(OpenPoseJsonTest, Body25WithBothHandsAndAFaceThatIsIgnored) {
  auto sut = parse_openpose_json(frame({person(25, 10)}));
  ASSERT_TRUE(sut) << sut.error().message;
  EXPECT_EQ(sut->body_model, "BODY_25");
  ASSERT_EQ(sut->people.size(), 1u);
  const auto& p = sut->people[0];
  EXPECT_EQ(p.person_id(), -1);
  ASSERT_EQ(p.body().size(), 25u);
  EXPECT_FLOAT_EQ(p.body()[1].x(), 11);
  EXPECT_FLOAT_EQ(p.body()[1].y(), 22);
  EXPECT_FLOAT_EQ(p.body()[1].confidence(), 0.8f);
  EXPECT_EQ(p.body()[4].confidence(), 0.0f) << "undetected parts stay 0,0,0";
  ASSERT_EQ(p.left_hand().size(), 21u);
  ASSERT_EQ(p.right_hand().size(), 21u);
  EXPECT_FLOAT_EQ(p.left_hand()[0].x(), 110);
  EXPECT_FLOAT_EQ(p.right_hand()[20].x(), 230);
  EXPECT_FLOAT_EQ(p.right_hand()[20].confidence(), 0.7f);
}

TEST(OpenPoseJsonTest, Coco18IsLabelledAndSeveralPeopleKeepTheirOrder) {
  auto sut = parse_openpose_json(frame({person(18, 0), person(18, 300), person(18, 600)}));
  ASSERT_TRUE(sut) << sut.error().message;
  EXPECT_EQ(sut->body_model, "COCO_18");
  ASSERT_EQ(sut->people.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    ASSERT_EQ(sut->people[i].body().size(), 18u);
    EXPECT_FLOAT_EQ(sut->people[i].body()[0].x(), 300.0f * static_cast<float>(i));
  }
}

TEST(OpenPoseJsonTest, NoPeopleIsAValidEmptyFrame) {
  ParseOptions opt;
  opt.default_body_model = "COCO_18";
  auto sut = parse_openpose_json("{\"version\":1.3,\"people\":[]}", opt);
  ASSERT_TRUE(sut) << sut.error().message;
  EXPECT_TRUE(sut->people.empty());
  EXPECT_EQ(sut->body_model, "COCO_18");
}

TEST(OpenPoseJsonTest, HandsOnlyOrMissingArraysAndNumericIdsAreAccepted) {
  auto sut = parse_openpose_json(
      "{\"people\":[{\"person_id\":7,\"pose_keypoints_2d\":[],\"hand_left_keypoints_2d\":" +
      triples(21, 0, 0.9) + "}]}");
  ASSERT_TRUE(sut) << sut.error().message;
  ASSERT_EQ(sut->people.size(), 1u);
  EXPECT_EQ(sut->people[0].person_id(), 7);
  EXPECT_TRUE(sut->people[0].body().empty());
  EXPECT_EQ(sut->people[0].left_hand().size(), 21u);
  EXPECT_TRUE(sut->people[0].right_hand().empty());
}

TEST(OpenPoseJsonTest, BrokenFilesAreClearErrors) {
  struct Case {
    std::string text;
    std::string says;
  };
  const std::vector<Case> cases = {
      {"", "not valid JSON"},
      {frame({person(25, 0)}).substr(0, 200), "not valid JSON"},  // truncated while being written
      {"[1,2,3]", "not an object"},
      {"{\"version\":1.3}", "no \"people\""},
      {"{\"people\":{}}", "not an array"},
      {"{\"people\":[3]}", "people[0] is not an object"},
      {"{\"people\":[{\"pose_keypoints_2d\":[1,2]}]}", "not x,y,c triples"},
      {"{\"people\":[{\"pose_keypoints_2d\":" + triples(19, 0, 1) + "}]}",
       "not BODY_25 (25) or COCO-18 (18)"},
      {"{\"people\":[{\"pose_keypoints_2d\":[1,\"2\",3]}]}",
       "pose_keypoints_2d[1] is not a number"},
      {"{\"people\":[{\"pose_keypoints_2d\":[1,null,3]}]}", "is not a number"},
      {"{\"people\":[{\"pose_keypoints_2d\":[1,2,-0.5]}]}", "negative confidence"},
      {"{\"people\":[{\"pose_keypoints_2d\":[1e300,2,0.5]}]}", "out of range"},
      {"{\"people\":[{\"hand_left_keypoints_2d\":" + triples(20, 0, 1) + "}]}", "not 21"},
      {frame({person(25, 0), person(18, 0)}), "but an earlier person is BODY_25"},
  };
  for (const auto& c : cases) {
    auto r = parse_openpose_json(c.text);
    ASSERT_FALSE(r) << c.text;
    EXPECT_NE(r.error().message.find(c.says), std::string::npos)
        << "'" << r.error().message << "' for " << c.text;
  }
}

TEST(OpenPoseJsonTest, FrameNumberIsTheLastDigitsOfTheName) {
  EXPECT_EQ(frame_index("video_000000000042_keypoints"), 42);
  EXPECT_EQ(frame_index("/a/b2/cam1_000000000007"), 7);
  EXPECT_EQ(frame_index("depth_0042"), 42);
  EXPECT_EQ(frame_index("12"), 12);
  EXPECT_FALSE(frame_index("depth"));
  EXPECT_FALSE(frame_index(""));
}

class TempDir : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::TempDir() + "/rgbd_gateway_" + std::to_string(getpid()) + "_" +
           testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ + "/" + name, std::ios::binary) << text;
  }
  std::string dir_;
};

using DepthPngTest = TempDir;

TEST_F(DepthPngTest, SixteenBitPngRoundTripsIntoA16UC1ImageWithTheIntrinsics) {
  cv::Mat m(48, 64, CV_16UC1);
  for (int y = 0; y < m.rows; ++y) {
    for (int x = 0; x < m.cols; ++x)
      m.at<uint16_t>(y, x) = static_cast<uint16_t>(x < 5 ? 0 : 1000 + 100 * y + x);
  }
  ASSERT_TRUE(cv::imwrite(dir_ + "/depth_000003.png", m));
  auto bytes = read_file(dir_ + "/depth_000003.png", 1 << 20);
  ASSERT_TRUE(bytes) << bytes.error().message;
  DepthFormat fmt;
  fmt.intrinsics.fx(500);
  fmt.intrinsics.fy(500);
  fmt.intrinsics.cx(31.5);
  fmt.intrinsics.cy(23.5);
  fmt.depth_unit_m = 0.001f;
  msg::DepthImage sut;
  ASSERT_TRUE(decode_depth_png(*bytes, fmt, sut));
  EXPECT_EQ(sut.width(), 64u);
  EXPECT_EQ(sut.height(), 48u);
  EXPECT_EQ(sut.step(), 128u);
  EXPECT_EQ(sut.encoding(), "16UC1");
  EXPECT_FLOAT_EQ(sut.depth_unit_m(), 0.001f);
  EXPECT_EQ(sut.intrinsics().width(), 64u) << "intrinsics without a size take the image's";
  EXPECT_EQ(sut.intrinsics().fx(), 500);
  auto px = [&](int x, int y) {
    const size_t i = static_cast<size_t>(y) * sut.step() + 2 * static_cast<size_t>(x);
    return static_cast<int>(sut.data()[i] | (sut.data()[i + 1] << 8));
  };
  EXPECT_EQ(px(0, 0), 0);
  EXPECT_EQ(px(10, 7), 1000 + 700 + 10);
  EXPECT_EQ(px(63, 47), 1000 + 4700 + 63);
  // and back: write_depth_png gives the same pixels
  ASSERT_TRUE(write_depth_png(dir_ + "/again.png", sut));
  const cv::Mat again = cv::imread(dir_ + "/again.png", cv::IMREAD_ANYDEPTH);
  ASSERT_EQ(again.type(), CV_16UC1);
  EXPECT_EQ(cv::countNonZero(again != m), 0);
}

TEST_F(DepthPngTest, EightBitTruncatedAndNonPngFilesAreClearErrors) {
  ASSERT_TRUE(cv::imwrite(dir_ + "/gray8.png", cv::Mat(8, 8, CV_8UC1, cv::Scalar(7))));
  msg::DepthImage out;
  auto r = decode_depth_png(*read_file(dir_ + "/gray8.png", 1 << 20), {}, out);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("not 16-bit"), std::string::npos) << r.error().message;
  ASSERT_TRUE(cv::imwrite(dir_ + "/d16.png", cv::Mat(64, 64, CV_16UC1, cv::Scalar(1234))));
  const std::string full = *read_file(dir_ + "/d16.png", 1 << 20);
  r = decode_depth_png(full.substr(0, full.size() / 2), {}, out);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("cannot be decoded"), std::string::npos) << r.error().message;
  r = decode_depth_png("{\"people\":[]}", {}, out);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("not a PNG"), std::string::npos);
  EXPECT_FALSE(read_file(dir_ + "/missing.png", 100));
  EXPECT_FALSE(read_file(dir_ + "/d16.png", 10)) << "over the size limit";
}

using FrameFilesTest = TempDir;

TEST_F(FrameFilesTest, ListsByFrameNumberAndFollowsNewFilesInOrder) {
  write("x_000000000010_keypoints.json", "{}");
  write("x_000000000002_keypoints.json", "{}");
  write("x_keypoints.json", "{}");    // no frame number: ignored
  write("x_000000000003.png", "{}");  // another suffix: ignored
  auto files = list_frame_files(dir_, "_keypoints.json");
  ASSERT_TRUE(files) << files.error().message;
  ASSERT_EQ(files->size(), 2u);
  EXPECT_EQ((*files)[0].index, 2);
  EXPECT_EQ((*files)[1].index, 10);
  EXPECT_GT((*files)[1].mtime_ns, 0);
  EXPECT_FALSE(list_frame_files(dir_ + "/nope", ".png"));

  DirectoryFollower sut(dir_, "_keypoints.json", 1'000'000'000);
  ASSERT_TRUE(sut.skip_existing());
  EXPECT_TRUE(sut.poll()->empty()) << "live: existing files are not replayed";
  write("x_000000000012_keypoints.json", "{}");
  write("x_000000000011_keypoints.json", "{}");
  auto fresh = sut.poll();
  ASSERT_TRUE(fresh);
  ASSERT_EQ(fresh->size(), 2u);
  EXPECT_EQ((*fresh)[0].index, 11);
  // 11 is still being written: retried within the settle time, given up after it
  EXPECT_TRUE(sut.retry((*fresh)[0], 0));
  EXPECT_TRUE(sut.retry((*fresh)[0], 500'000'000));
  EXPECT_EQ(sut.poll()->front().index, 11);
  EXPECT_FALSE(sut.retry((*fresh)[0], 1'000'000'001));
  sut.done((*fresh)[1]);
  EXPECT_TRUE(sut.poll()->empty());
  EXPECT_EQ(sut.last_index(), 12);
}

}  // namespace
}  // namespace mimic::rgbd_gateway
