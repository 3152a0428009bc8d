#include <gtest/gtest.h>

#include <cmath>
#include <deque>

#include "mimic/learning/predictor.hpp"
#include "model_fixture.hpp"

namespace mimic::learning {
namespace {

const std::vector<std::string> kFeatures = {"noise", "y", "x"};

// The feature vector of sample t (x and y vary, "noise" is not a model input).
std::vector<double> features_at(int t) { return {100.0 + t, std::cos(0.3 * t), std::sin(0.2 * t)}; }

TEST(PredictorTest, WindowedPredictorEqualsDirectComputation) {
  for (uint32_t stride : {1u, 3u}) {
    auto model = test::small_joint("a", 4, 5);  // inputs x, y; window 4
    model.stride = stride;
    auto sut = WindowedPredictor::create(model, kFeatures);
    ASSERT_TRUE(sut) << sut.error().message;
    auto direct = Mlp::create(model);
    ASSERT_TRUE(direct);
    EXPECT_EQ(sut->history(), 3u * stride + 1u);
    for (int t = 0; t < 30; ++t) {
      const auto f = features_at(t);
      const auto y = sut->predict(f);
      ASSERT_TRUE(y);
      // Direct: lag k = sample t - k * stride, clamped to the first sample (t = 0).
      std::vector<double> x;
      for (int k = 0; k < 4; ++k) {
        const auto fk = features_at(std::max(0, t - k * static_cast<int>(stride)));
        x.push_back(fk[2]);  // x
        x.push_back(fk[1]);  // y
      }
      EXPECT_DOUBLE_EQ(*y, direct->predict(x)) << "t " << t << " stride " << stride;
    }
  }
}

TEST(PredictorTest, InvalidSamplesAreNotPushed) {
  auto model = test::small_joint("a", 3, 4);
  auto sut = WindowedPredictor::create(model, kFeatures);
  auto ref = WindowedPredictor::create(model, kFeatures);
  ASSERT_TRUE(sut && ref);
  for (int t = 0; t < 10; ++t) {
    ASSERT_TRUE(ref->predict(features_at(t)));
    ASSERT_TRUE(sut->predict(features_at(t)));
    // Garbage between good samples changes nothing.
    auto bad = features_at(t);
    bad[2] = NAN;
    EXPECT_FALSE(sut->predict(bad));
    bad = features_at(t);
    bad[1] = INFINITY;
    EXPECT_FALSE(sut->predict(bad));
    EXPECT_FALSE(sut->predict(std::vector<double>{1.0, 2.0}));  // wrong size
  }
  // A NaN in a feature the model does not use is fine.
  auto f = features_at(10);
  f[0] = NAN;
  const auto a = sut->predict(f);
  const auto b = ref->predict(features_at(10));
  ASSERT_TRUE(a && b);
  EXPECT_DOUBLE_EQ(*a, *b);
}

TEST(PredictorTest, ResetForgetsTheHistory) {
  auto model = test::small_joint("a", 5, 4);
  auto sut = WindowedPredictor::create(model, kFeatures);
  auto fresh = WindowedPredictor::create(model, kFeatures);
  ASSERT_TRUE(sut && fresh);
  for (int t = 0; t < 12; ++t) sut->predict(features_at(t));
  sut->reset();
  for (int t = 40; t < 45; ++t)
    EXPECT_DOUBLE_EQ(*sut->predict(features_at(t)), *fresh->predict(features_at(t)));
}

TEST(PredictorTest, MissingFeatureIsAnError) {
  auto model = test::small_joint("a", 1, 3, {"x", "elbow"});
  auto r = WindowedPredictor::create(model, kFeatures);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("'elbow'"), std::string::npos) << r.error().message;
}

TEST(PredictorTest, ModelPredictorRunsEveryJointAndHoldsInvalidOnes) {
  Model model;
  model.robot = "r";
  model.joints = {test::small_joint("a", 1, 3, {"x"}), test::small_joint("b", 2, 3, {"y"}),
                  test::small_joint("c", 1, 3, {"x", "y"})};
  auto sut = ModelPredictor::create(model, kFeatures);
  ASSERT_TRUE(sut) << sut.error().message;
  ASSERT_EQ(sut->joint_count(), 3u);
  EXPECT_EQ(sut->joint_names(), (std::vector<std::string>{"a", "b", "c"}));
  std::vector<double> out(3, -7.0);
  EXPECT_EQ(sut->predict(features_at(1), out), 3u);
  for (const double v : out) {
    EXPECT_GE(v, -1.0);
    EXPECT_LE(v, 2.0);
  }
  const auto before = out;
  auto f = features_at(2);
  f[1] = NAN;  // y: joints b and c cannot run, a can
  EXPECT_EQ(sut->predict(f, out), 1u);
  auto a_alone = WindowedPredictor::create(model.joints[0], kFeatures);
  ASSERT_TRUE(a_alone);
  a_alone->predict(features_at(1));
  EXPECT_DOUBLE_EQ(out[0], *a_alone->predict(f));
  EXPECT_EQ(out[1], before[1]);
  EXPECT_EQ(out[2], before[2]);
  std::vector<double> wrong(2);
  EXPECT_EQ(sut->predict(features_at(3), wrong), 0u);
  EXPECT_EQ(sut->predict(std::vector<double>{1.0}, out), 0u);
}

}  // namespace
}  // namespace mimic::learning
