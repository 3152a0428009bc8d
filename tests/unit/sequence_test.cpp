#include <gtest/gtest.h>

#include "mimic/core/dds.hpp"

namespace mimic::dds::detail {
namespace {

TEST(SequenceTrackerTest, CountsGapsPerWriter) {
  SequenceTracker sut;
  for (uint64_t s : {1, 2, 3, 7, 8}) sut.observe(1, s);  // 4, 5, 6 missing
  for (uint64_t s : {10, 11, 13}) sut.observe(2, s);  // 12 missing; first sample sets the baseline
  EXPECT_EQ(sut.gaps(), 4u);
  EXPECT_EQ(sut.received(), 8u);
  EXPECT_EQ(sut.out_of_order(), 0u);
}

TEST(SequenceTrackerTest, DuplicatesAndReorderedSamplesAreNotGaps) {
  SequenceTracker sut;
  for (uint64_t s : {1, 2, 2, 4, 3}) sut.observe(9, s);
  EXPECT_EQ(sut.gaps(), 1u);
  EXPECT_EQ(sut.out_of_order(), 2u);
}

}  // namespace
}  // namespace mimic::dds::detail
