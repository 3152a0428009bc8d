#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mimic/learning/mlp.hpp"
#include "model_fixture.hpp"

namespace mimic::learning {
namespace {

// 2 inputs, 2 hidden units: every number by hand.
JointModel tiny() {
  JointModel m;
  m.joint = "j";
  m.inputs = {"u", "v"};
  m.hidden = 2;
  m.normalisation.input_mean = {1.0, -1.0};
  m.normalisation.input_scale = {2.0, 0.5};
  m.normalisation.output_lower = -1.0;
  m.normalisation.output_upper = 2.0;
  //           W1 (row per hidden unit)  b1          w2          b2
  m.weights = {0.5, -0.25, 1.0, 0.5, 0.1, -0.2, 0.8, -0.4, 0.05};
  return m;
}

TEST(MlpTest, ForwardMatchesHandComputation) {
  auto sut = Mlp::create(tiny());
  ASSERT_TRUE(sut) << sut.error().message;
  // x = (3, -0.5) -> normalised (1, 1); z = (0.35, 1.3);
  // y_n = 0.05 + 0.8 tanh(0.35) - 0.4 tanh(1.3) = -0.0255888282562568
  // a = -1 + (y_n + 1) / 2 * 3 = 0.4616167576156147 rad
  const double x[] = {3.0, -0.5};
  EXPECT_NEAR(sut->predict_normalised(x), -0.0255888282562568, 1e-9);
  EXPECT_NEAR(sut->predict(x), 0.4616167576156147, 1e-9);
  EXPECT_EQ(sut->input_size(), 2u);
  EXPECT_EQ(sut->hidden(), 2u);
  EXPECT_NEAR(sut->to_normalised(sut->to_radians(0.3)), 0.3, 1e-12);
}

TEST(MlpTest, OutputIsClippedToTheJointRange) {
  auto m = tiny();
  m.weights.back() = 5.0;  // b2 far above the range
  auto hi = Mlp::create(m);
  ASSERT_TRUE(hi);
  const double x[] = {3.0, -0.5};
  EXPECT_EQ(hi->predict(x), 2.0);
  EXPECT_GT(hi->predict_normalised(x), 1.0);
  m.weights.back() = -5.0;
  EXPECT_EQ(Mlp::create(m)->predict(x), -1.0);
}

TEST(MlpTest, ActivationMatchesStdTanh) {
  // Large random nets against a reference using std::tanh.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    auto m = test::small_joint("a", 1, 20, {"x", "y", "z"});
    for (auto& w : m.weights) w = u(rng);
    auto sut = Mlp::create(m);
    ASSERT_TRUE(sut);
    const double x[] = {u(rng), u(rng), u(rng)};
    double ref = m.weights.back();
    for (size_t h = 0; h < 20; ++h) {
      double z = m.weights[60 + h];
      for (size_t i = 0; i < 3; ++i) z += m.weights[h * 3 + i] * (x[i] - 0.5) / 2.0;
      ref += m.weights[80 + h] * std::tanh(z);
    }
    EXPECT_NEAR(sut->predict_normalised(x), ref, 1e-8);
  }
}

TEST(MlpTest, CreateRejectsBadModels) {
  auto m = tiny();
  m.weights.pop_back();
  auto r = Mlp::create(m);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("8 weights, expected 9"), std::string::npos)
      << r.error().message;
  m = tiny();
  m.weights[2] = NAN;
  EXPECT_FALSE(Mlp::create(m));
  m = tiny();
  m.activation = "relu";
  EXPECT_FALSE(Mlp::create(m));
  m = tiny();
  m.normalisation.input_scale[1] = 0.0;
  EXPECT_FALSE(Mlp::create(m));
  m = tiny();
  m.normalisation.output_upper = m.normalisation.output_lower;
  EXPECT_FALSE(Mlp::create(m));
  m = tiny();
  m.window = 0;
  EXPECT_FALSE(Mlp::create(m));
  m = tiny();
  m.inputs = {"u", "u"};
  EXPECT_FALSE(Mlp::create(m));
}

}  // namespace
}  // namespace mimic::learning
