// Bytes from the network are untrusted: deserialising truncated or corrupted CDR of any message
// type must fail cleanly (false) or succeed, never crash, hang or allocate without bound.
#include <gtest/gtest.h>

#include <random>

#include "mimic/core/type_support_def.hpp"
#include "mimic/msg/introspect.hpp"

namespace mimic {
namespace {

template <class T>
void fuzz_type(std::mt19937& rng, int& rejected, int& accepted) {
  const dds::TypeSupport& ts = dds::type_support<T>();
  T original;
  msg::fill_nondefault(original, 3);
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(ts.serialize(&original, bytes));
  {
    T back;
    ASSERT_TRUE(ts.deserialize(bytes.data(), bytes.size(), &back)) << ts.name;
    EXPECT_TRUE(msg::diff(original, back).empty()) << ts.name;
  }
  for (size_t cut = 0; cut < bytes.size(); cut += 1 + bytes.size() / 64) {
    T out;
    ts.deserialize(bytes.data(), cut, &out) ? ++accepted : ++rejected;
  }
  for (int i = 0; i < 200; ++i) {
    std::vector<uint8_t> bad = bytes;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) bad[4 + rng() % (bad.size() - 4)] = static_cast<uint8_t>(rng());
    if (rng() % 3 == 0 && bad.size() > 8) {  // a huge sequence length
      const size_t at = 4 + (rng() % ((bad.size() - 8) / 4)) * 4;
      bad[at] = bad[at + 1] = bad[at + 2] = 0xff;
      bad[at + 3] = 0x7f;
    }
    T out;
    ts.deserialize(bad.data(), bad.size(), &out) ? ++accepted : ++rejected;
  }
}

template <class... Ts>
void fuzz_all(msg::TypeList<Ts...>, std::mt19937& rng, int& rejected, int& accepted) {
  (fuzz_type<Ts>(rng, rejected, accepted), ...);
}

TEST(CdrRobustnessTest, CorruptOrTruncatedSamplesOfEveryTypeAreRejectedWithoutCrashing) {
  std::mt19937 rng(42);
  int rejected = 0, accepted = 0;
  fuzz_all(msg::AllMessages{}, rng, rejected, accepted);
  EXPECT_GT(rejected, 0) << "truncated samples must be rejected";
  RecordProperty("rejected", rejected);
  RecordProperty("accepted", accepted);
}

TEST(CdrRobustnessTest, TooShortForAnEncapsulationHeaderIsRejected) {
  const auto& ts = dds::type_support<msg::Speech>();
  const uint8_t two[2] = {0, 1};
  msg::Speech out;
  EXPECT_FALSE(ts.deserialize(two, 2, &out));
}

}  // namespace
}  // namespace mimic
