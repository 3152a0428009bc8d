#include <gtest/gtest.h>

#include "mimic/learning/dataset.hpp"
#include "synthetic.hpp"

namespace mimic::learning {
namespace {

TEST(DatasetTest, SyntheticDatasetsAreValid) {
  EXPECT_TRUE(validate(test::function_dataset()));
  EXPECT_TRUE(validate(test::robot_dataset(4, 2, 2, 10)));
}

TEST(DatasetTest, ValidateNamesTheProblem) {
  auto d = test::function_dataset(1, 2, 5);
  d.motions[1].samples[3].features.pop_back();
  auto r = validate(d);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("motion0#1 sample 3: 1 features, expected 2"), std::string::npos)
      << r.error().message;

  d = test::function_dataset(1, 2, 5);
  d.ranges[0] = {1.0, -1.0};
  EXPECT_FALSE(validate(d));
  d = test::function_dataset(1, 2, 5);
  d.motions[0].samples[2].joints[0] = NAN;
  EXPECT_FALSE(validate(d));
  d = test::function_dataset(1, 2, 5);
  d.feature_names = {"x", "x"};
  EXPECT_FALSE(validate(d));
  d = test::function_dataset(1, 2, 5);
  d.joint_inputs = {{"a", {"nope"}}};
  EXPECT_FALSE(validate(d));
  d = test::function_dataset(1, 2, 5);
  d.motions[0].samples[2].stamp_ns = -1;
  EXPECT_FALSE(validate(d));
  // NaN features are allowed (sensor dropouts are skipped where the data are used).
  d = test::function_dataset(1, 2, 5);
  d.motions[0].samples[2].features[0] = NAN;
  EXPECT_TRUE(validate(d));
}

TEST(DatasetTest, MergeAppendsMotionsAndReordersColumns) {
  auto a = test::function_dataset(1, 2, 5);
  auto b = test::function_dataset(2, 1, 5);
  // b lists its features in the other order.
  b.feature_names = {"y", "x"};
  for (auto& m : b.motions)
    for (auto& s : m.samples) std::swap(s.features[0], s.features[1]);
  const Dataset ds[] = {a, b};
  auto m = merge(ds);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->motions.size(), 4u);
  EXPECT_EQ(m->feature_names, (std::vector<std::string>{"x", "y"}));
  const auto orig = test::function_dataset(2, 1, 5);
  EXPECT_EQ(m->motions[2].samples[3].features, orig.motions[0].samples[3].features);
}

TEST(DatasetTest, MergeRejectsAnotherRobotOrOtherNames) {
  auto a = test::function_dataset(1, 1, 5);
  auto b = a;
  b.robot = "other";
  const Dataset ds1[] = {a, b};
  EXPECT_FALSE(merge(ds1));
  b = a;
  b.feature_names = {"x", "z"};
  const Dataset ds2[] = {a, b};
  EXPECT_FALSE(merge(ds2));
  b = a;
  b.ranges[0].upper = 2.0;
  const Dataset ds3[] = {a, b};
  EXPECT_FALSE(merge(ds3));
  EXPECT_FALSE(merge({}));
}

TEST(DatasetTest, SplitByFractionHoldsOutTheLastRepetitions) {
  const auto d = test::function_dataset(3, 5, 10);
  auto s = split(d, {{}, 0.2});
  ASSERT_TRUE(s);
  EXPECT_EQ(s->train.motions.size(), 12u);
  ASSERT_EQ(s->heldout.motions.size(), 3u);
  for (const auto& m : s->heldout.motions) EXPECT_EQ(m.repetition, 4u);
  for (const auto& m : s->train.motions) EXPECT_LT(m.repetition, 4u);
  // 0.99 of 5 rounds to 5: clamped to 4, a motion always keeps one training repetition.
  s = split(d, {{}, 0.99});
  ASSERT_TRUE(s);
  EXPECT_EQ(s->train.motions.size(), 3u);
  // No held-out set.
  s = split(d, {{}, 0.0});
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->heldout.motions.empty());
}

TEST(DatasetTest, SplitByNameAndRepetition) {
  const auto d = test::function_dataset(3, 5, 10);
  auto s = split(d, {{"motion1", "motion0#2"}, 0.0});
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->heldout.motions.size(), 6u);
  EXPECT_EQ(s->train.motions.size(), 9u);
  EXPECT_FALSE(split(d, {{"nope"}, 0.0}));
  EXPECT_FALSE(split(d, {{"motion0#9"}, 0.0}));
  EXPECT_FALSE(split(d, {{"motion0#x"}, 0.0}));
  EXPECT_FALSE(split(d, {{}, 1.0}));
  EXPECT_FALSE(split(d, {{"motion0", "motion1", "motion2"}, 0.0}));  // nothing left to train on
}

}  // namespace
}  // namespace mimic::learning
