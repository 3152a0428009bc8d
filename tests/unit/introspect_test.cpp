#include <gtest/gtest.h>

#include "mimic/msg/introspect.hpp"

namespace mimic::msg {
namespace {

TEST(IntrospectTest, FlattenListsEveryFieldInIdlOrder) {
  JointState sut;
  sut.robot("nao");
  sut.names({"HeadYaw", "HeadPitch"});
  sut.positions({0.5, -0.25});
  const auto fields = flatten(sut);
  ASSERT_GE(fields.size(), 5u);
  EXPECT_EQ(fields[0].first, "header.source_stamp_ns");
  EXPECT_EQ(fields[4].first, "robot");
  EXPECT_EQ(fields[4].second, "\"nao\"");
  EXPECT_NE(to_text(sut).find("positions[1]: -0.25"), std::string::npos);
}

TEST(IntrospectTest, DiffNamesTheFieldThatDiffers) {
  HandTarget a, b;
  fill_nondefault(a, 5);
  fill_nondefault(b, 5);
  EXPECT_TRUE(diff(a, b).empty());
  b.right().pose().orientation().z(9.0);
  const auto d = diff(a, b);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].rfind("right.pose.orientation.z: ", 0), 0u) << d[0];
}

TEST(IntrospectTest, ByteSequencesAreSummarisedBySizeAndHash) {
  CompressedImage a;
  a.data().assign(1000, 7);
  CompressedImage b = a;
  b.data()[999] = 8;
  EXPECT_EQ(diff(a, b).size(), 1u);
  EXPECT_NE(to_text(a).find("<1000 bytes"), std::string::npos);
}

}  // namespace
}  // namespace mimic::msg
