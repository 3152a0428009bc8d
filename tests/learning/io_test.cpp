#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "mimic/learning/io.hpp"
#include "mimic_learning.pb.h"
#include "model_fixture.hpp"
#include "synthetic.hpp"

namespace mimic::learning {
namespace {

namespace fs = std::filesystem;

class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mimic_learning_io_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write_bytes(const fs::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary) << bytes;
  }
  fs::path dir_;
};

Model two_joint_model() {
  Model m;
  m.robot = "test_bot";
  m.joints = {test::small_joint("a"), test::small_joint("b", 3, 4)};
  m.joints[1].report.heldout_error_pct.reset();
  m.joints[1].trainer = "lm";
  m.joints[1].stride = 2;
  return m;
}

TEST_F(IoTest, DatasetRoundTrip) {
  auto d = test::function_dataset(2, 3, 7);
  d.joint_inputs = {{"a", {"x", "y"}}};
  d.motions[1].samples[2].features[1] = NAN;  // a dropout survives the round trip
  const auto path = dir_ / "d.pb";
  ASSERT_TRUE(save_dataset(path, d));
  auto back = load_dataset(path);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->version, kDatasetVersion);
  EXPECT_EQ(back->robot, d.robot);
  EXPECT_EQ(back->feature_names, d.feature_names);
  EXPECT_EQ(back->joint_names, d.joint_names);
  ASSERT_EQ(back->ranges.size(), 1u);
  EXPECT_EQ(back->ranges[0].lower, d.ranges[0].lower);
  EXPECT_EQ(back->ranges[0].upper, d.ranges[0].upper);
  EXPECT_EQ(back->rate_hz, d.rate_hz);
  ASSERT_EQ(back->motions.size(), d.motions.size());
  for (size_t m = 0; m < d.motions.size(); ++m) {
    EXPECT_EQ(back->motions[m].name, d.motions[m].name);
    EXPECT_EQ(back->motions[m].repetition, d.motions[m].repetition);
    ASSERT_EQ(back->motions[m].samples.size(), d.motions[m].samples.size());
    for (size_t s = 0; s < d.motions[m].samples.size(); ++s) {
      const auto& a = d.motions[m].samples[s];
      const auto& b = back->motions[m].samples[s];
      EXPECT_EQ(a.stamp_ns, b.stamp_ns);
      EXPECT_EQ(a.joints, b.joints);
      ASSERT_EQ(a.features.size(), b.features.size());
      for (size_t f = 0; f < a.features.size(); ++f)
        if (std::isnan(a.features[f]))
          EXPECT_TRUE(std::isnan(b.features[f]));
        else
          EXPECT_EQ(a.features[f], b.features[f]);
    }
  }
  ASSERT_EQ(back->joint_inputs.size(), 1u);
  EXPECT_EQ(back->joint_inputs[0].inputs, (std::vector<std::string>{"x", "y"}));
}

TEST_F(IoTest, ModelRoundTrip) {
  const Model m = two_joint_model();
  const auto path = dir_ / "m.pb";
  ASSERT_TRUE(save_model(path, m));
  auto back = load_model(path);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->robot, "test_bot");
  ASSERT_EQ(back->joints.size(), 2u);
  for (size_t j = 0; j < 2; ++j) {
    const auto& a = m.joints[j];
    const auto& b = back->joints[j];
    EXPECT_EQ(a.joint, b.joint);
    EXPECT_EQ(a.inputs, b.inputs);
    EXPECT_EQ(a.window, b.window);
    EXPECT_EQ(a.stride, b.stride);
    EXPECT_EQ(a.hidden, b.hidden);
    EXPECT_EQ(a.activation, b.activation);
    EXPECT_EQ(a.weights, b.weights);
    EXPECT_EQ(a.normalisation.input_mean, b.normalisation.input_mean);
    EXPECT_EQ(a.normalisation.input_scale, b.normalisation.input_scale);
    EXPECT_EQ(a.normalisation.output_lower, b.normalisation.output_lower);
    EXPECT_EQ(a.normalisation.output_upper, b.normalisation.output_upper);
    EXPECT_EQ(a.trainer, b.trainer);
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.report.train_error_pct, b.report.train_error_pct);
    EXPECT_EQ(a.report.heldout_error_pct, b.report.heldout_error_pct);
    EXPECT_EQ(a.report.seconds, b.report.seconds);
    EXPECT_EQ(a.report.evaluations, b.report.evaluations);
  }
  EXPECT_FALSE(back->joints[1].report.heldout_error_pct.has_value());
}

TEST_F(IoTest, WrongVersionIsNamed) {
  auto bytes = encode_model(two_joint_model());
  ASSERT_TRUE(bytes);
  // Field 1 (version, varint) is serialised first: 0x08 <value>.
  ASSERT_EQ((*bytes)[0], '\x08');
  ASSERT_EQ((*bytes)[1], '\x01');
  (*bytes)[1] = '\x02';
  write_bytes(dir_ / "v2.pb", *bytes);
  auto r = load_model(dir_ / "v2.pb");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("model version 2, this build reads version 1"),
            std::string::npos)
      << r.error().message;

  auto ds = encode_dataset(test::function_dataset(1, 1, 3));
  ASSERT_TRUE(ds);
  (*ds)[1] = '\x07';
  auto rd = decode_dataset(*ds);
  ASSERT_FALSE(rd);
  EXPECT_NE(rd.error().message.find("dataset version 7"), std::string::npos) << rd.error().message;
}

TEST_F(IoTest, TruncatedFilesAreRejected) {
  auto bytes = encode_dataset(test::function_dataset(2, 3, 20));
  ASSERT_TRUE(bytes);
  // Cut inside a message: the protobuf parser fails.
  auto r = decode_dataset(std::string_view(*bytes).substr(0, bytes->size() / 2 + 3));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("truncated"), std::string::npos) << r.error().message;
  // Cut exactly after a whole motion: only the trailing sample count can tell.
  pb::Dataset msg;
  ASSERT_TRUE(msg.ParseFromString(*bytes));
  msg.mutable_motions()->RemoveLast();
  auto cut = msg.SerializeAsString();  // still has the old count
  auto r2 = decode_dataset(cut);
  ASSERT_FALSE(r2);
  EXPECT_NE(r2.error().message.find("truncated dataset"), std::string::npos) << r2.error().message;
  msg.clear_sample_count();
  auto r3 = decode_dataset(msg.SerializeAsString());
  ASSERT_FALSE(r3);
  EXPECT_NE(r3.error().message.find("truncated dataset"), std::string::npos);

  auto mb = encode_model(two_joint_model());
  ASSERT_TRUE(mb);
  for (size_t n : {size_t{1}, size_t{5}, mb->size() / 2, mb->size() - 1}) {
    auto rm = decode_model(std::string_view(*mb).substr(0, n));
    EXPECT_FALSE(rm) << "cut at " << n;
  }
}

TEST_F(IoTest, NonProtobufAndOtherFilesAreRejected) {
  write_bytes(dir_ / "text.pb", "robot: nao_v5\njoints: [LShoulderPitch]\n");
  auto r = load_dataset(dir_ / "text.pb");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("text.pb"), std::string::npos);
  EXPECT_NE(r.error().message.find("not a"), std::string::npos) << r.error().message;
  EXPECT_FALSE(load_model(dir_ / "text.pb"));

  write_bytes(dir_ / "empty.pb", "");
  EXPECT_FALSE(load_dataset(dir_ / "empty.pb"));
  EXPECT_FALSE(load_model(dir_ / "empty.pb"));

  auto missing = load_model(dir_ / "missing.pb");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("cannot open"), std::string::npos);
  EXPECT_FALSE(load_model(dir_));  // a directory

  // A model is not a dataset and back.
  ASSERT_TRUE(save_model(dir_ / "m.pb", two_joint_model()));
  ASSERT_TRUE(save_dataset(dir_ / "d.pb", test::function_dataset(1, 2, 5)));
  auto r1 = load_dataset(dir_ / "m.pb");
  ASSERT_FALSE(r1);
  EXPECT_NE(r1.error().message.find("not a"), std::string::npos) << r1.error().message;
  auto r2 = load_model(dir_ / "d.pb");
  ASSERT_FALSE(r2);
  EXPECT_NE(r2.error().message.find("not a"), std::string::npos) << r2.error().message;

  // Random bytes.
  std::string junk(4096, '\0');
  uint32_t s = 12345;
  for (auto& c : junk) c = static_cast<char>((s = s * 1664525u + 1013904223u) >> 24);
  EXPECT_FALSE(decode_dataset(junk));
  EXPECT_FALSE(decode_model(junk));
}

TEST_F(IoTest, SizeMismatchesAreRejected) {
  // Written by someone else: weights do not fit inputs x window x hidden.
  pb::Model msg;
  msg.set_version(kModelVersion);
  auto* j = msg.add_joints();
  j->set_joint("a");
  j->add_inputs("x");
  j->add_inputs("y");
  j->add_inputs("z");
  j->set_window(1);
  j->set_stride(1);
  j->set_hidden(20);
  j->set_activation("tanh");
  for (int i = 0; i < 3; ++i) {
    j->mutable_normalisation()->add_input_mean(0.0);
    j->mutable_normalisation()->add_input_scale(1.0);
  }
  j->mutable_normalisation()->set_output_lower(-1.0);
  j->mutable_normalisation()->set_output_upper(1.0);
  for (int i = 0; i < 100; ++i) j->add_weights(0.1);
  msg.set_joint_count(1);
  auto r = decode_model(msg.SerializeAsString());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("100 weights, expected 101"), std::string::npos)
      << r.error().message;
  j->add_weights(0.1);
  EXPECT_TRUE(decode_model(msg.SerializeAsString()));
  j->mutable_normalisation()->add_input_mean(0.0);  // 4 means for 3 inputs
  EXPECT_FALSE(decode_model(msg.SerializeAsString()));

  // A dataset sample with a missing joint value.
  auto d = test::function_dataset(1, 1, 3);
  pb::Dataset dm;
  ASSERT_TRUE(dm.ParseFromString(*encode_dataset(d)));
  dm.mutable_motions(0)->mutable_samples(1)->clear_joints();
  auto rd = decode_dataset(dm.SerializeAsString());
  ASSERT_FALSE(rd);
  EXPECT_NE(rd.error().message.find("0 joint values, expected 1"), std::string::npos)
      << rd.error().message;

  // The writer refuses invalid data too.
  Model bad = two_joint_model();
  bad.joints[0].weights.pop_back();
  EXPECT_FALSE(save_model(dir_ / "bad.pb", bad));
  EXPECT_FALSE(fs::exists(dir_ / "bad.pb"));
}

}  // namespace
}  // namespace mimic::learning
