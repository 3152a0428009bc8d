// Bytes from the network are untrusted: deserialising truncated or corrupted CDR of any message
// type, on either backend's decoder, must fail cleanly (false) or succeed with a message that
// round-trips; never crash, throw, over-read or allocate without bound. Every input is a heap
// buffer of exactly its length, so an over-read is an AddressSanitizer heap-buffer-overflow.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <random>

#include "mimic/core/type_support_def.hpp"
#include "mimic/msg/introspect.hpp"

namespace mimic {
namespace {

using Decode = bool (*)(const uint8_t*, size_t, void*);

struct Path {
  const char* name;
  Decode (*of)(const dds::TypeSupport&);
};
// the Cyclone backend decodes with TypeSupport::deserialize, the Fast DDS backend with the
// registered type's deserialize() (reached through the fast_deserialize hook)
const Path kPaths[] = {{"cyclone", [](const dds::TypeSupport& ts) { return ts.deserialize; }},
                       {"fast", [](const dds::TypeSupport& ts) { return ts.fast_deserialize; }}};

struct Tally {
  int rejected = 0;
  int accepted = 0;
  int reencoded_differently = 0;  // accepted, but encode(decoded) decodes to another message
};

// Decodes a copy of bytes[0, n) held in a heap block of exactly n bytes. When accepted, the
// message's encoding must be a fixpoint: e1 = encode(decoded) decodes, and encode(decode(e1)) ==
// e1. (decode(e1) may differ from the decoded message: Fast CDR accepts a string with a NUL inside,
// and encodes it up to that NUL.)
template <class T>
bool decode_exact(const dds::TypeSupport& ts, Decode decode, const uint8_t* bytes, size_t n, T& out,
                  Tally& tally) {
  std::unique_ptr<uint8_t[]> exact(new uint8_t[n]);
  if (n > 0) std::memcpy(exact.get(), bytes, n);
  if (!decode(exact.get(), n, &out)) {
    ++tally.rejected;
    return false;
  }
  ++tally.accepted;
  std::vector<uint8_t> once, twice;
  EXPECT_TRUE(ts.serialize(&out, once)) << ts.name;
  T back;
  EXPECT_TRUE(decode(once.data(), once.size(), &back))
      << ts.name << ": its own encoding does not decode";
  if (!msg::diff(out, back).empty()) ++tally.reencoded_differently;
  EXPECT_TRUE(ts.serialize(&back, twice)) << ts.name;
  EXPECT_EQ(once, twice) << ts.name << ": encode(decode(e1)) != e1";
  return true;
}

template <class T>
void check_type(std::mt19937& rng, Tally& tally) {
  const dds::TypeSupport& ts = dds::type_support<T>();
  T original;
  msg::fill_nondefault(original, 3);
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(ts.serialize(&original, bytes));
  std::vector<std::vector<uint8_t>> corrupt;
  for (int i = 0; i < 200; ++i) {
    std::vector<uint8_t> bad = bytes;
    const int flips = 1 + static_cast<int>(rng() % 4);
    // the encapsulation header too (1 in 8): an unknown kind or big endian
    for (int f = 0; f < flips; ++f) {
      const size_t at = rng() % 8 == 0 ? rng() % 4 : 4 + rng() % (bad.size() - 4);
      bad[at] = static_cast<uint8_t>(rng());
    }
    if (rng() % 3 == 0 && bad.size() > 8) {  // a huge sequence / string length
      const size_t at = 4 + (rng() % ((bad.size() - 8) / 4)) * 4;
      bad[at] = bad[at + 1] = bad[at + 2] = 0xff;
      bad[at + 3] = 0x7f;
    }
    corrupt.push_back(std::move(bad));
  }
  for (const Path& path : kPaths) {
    SCOPED_TRACE(std::string(ts.name) + " on the " + path.name + " path");
    const Decode decode = path.of(ts);
    ASSERT_NE(decode, nullptr);
    {
      T back;
      ASSERT_TRUE(decode_exact(ts, decode, bytes.data(), bytes.size(), back, tally));
      EXPECT_TRUE(msg::diff(original, back).empty());
      std::vector<uint8_t> again;
      ASSERT_TRUE(ts.serialize(&back, again));
      EXPECT_EQ(again, bytes);
    }
    // the encoding has no trailing padding: every proper prefix lacks a byte of some field
    for (size_t cut = 0; cut < bytes.size(); cut += 1 + bytes.size() / 97) {
      T out;
      EXPECT_FALSE(decode_exact(ts, decode, bytes.data(), cut, out, tally))
          << "accepted " << cut << " of " << bytes.size() << " bytes";
    }
    T last;
    EXPECT_FALSE(decode_exact(ts, decode, bytes.data(), bytes.size() - 1, last, tally));
    for (const auto& bad : corrupt) {
      T out;
      decode_exact(ts, decode, bad.data(), bad.size(), out, tally);
    }
  }
  // both backends' decoders agree on every corrupt input
  for (const auto& bad : corrupt) {
    T a, b;
    const bool ok_a = ts.deserialize(bad.data(), bad.size(), &a);
    const bool ok_b = ts.fast_deserialize(bad.data(), bad.size(), &b);
    EXPECT_EQ(ok_a, ok_b) << ts.name;
    if (ok_a && ok_b) {
      EXPECT_TRUE(msg::diff(a, b).empty()) << ts.name;
    }
  }
}

template <class... Ts>
void check_all(msg::TypeList<Ts...>, std::mt19937& rng, Tally& tally) {
  (check_type<Ts>(rng, tally), ...);
}

TEST(CdrRobustnessTest, CorruptOrTruncatedSamplesOfEveryTypeAreRejectedOrRoundTripOnBothPaths) {
  std::mt19937 rng(42);
  Tally tally;
  check_all(msg::EveryMessage{}, rng, tally);
  EXPECT_GT(tally.rejected, 0);
  EXPECT_GT(tally.accepted, 0);
  RecordProperty("rejected", tally.rejected);
  RecordProperty("accepted", tally.accepted);
  RecordProperty("reencoded_differently", tally.reencoded_differently);
  std::printf("rejected %d, accepted %d (of which %d re-encode to another message)\n",
              tally.rejected, tally.accepted, tally.reencoded_differently);
}

TEST(CdrRobustnessTest, TooShortForAnEncapsulationHeaderIsRejected) {
  const auto& ts = dds::type_support<msg::Speech>();
  for (const Path& path : kPaths) {
    Tally tally;
    const uint8_t two[2] = {0, 1};
    msg::Speech out;
    EXPECT_FALSE(decode_exact(ts, path.of(ts), two, 2, out, tally)) << path.name;
    EXPECT_FALSE(decode_exact(ts, path.of(ts), two, 0, out, tally)) << path.name;
  }
}

// fastddsgen's deserialize() lets BadParamException through (found by this test): an unknown
// encapsulation kind or a boolean byte that is not 0/1 must be a clean `false` on both paths.
TEST(CdrRobustnessTest, BadEncapsulationKindOrBooleanByteIsRejectedOnBothPaths) {
  const auto& ts = dds::type_support<msg::EStop>();
  msg::EStop off, on;
  on.engage(true);
  std::vector<uint8_t> off_bytes, bytes;
  ASSERT_TRUE(ts.serialize(&off, off_bytes));
  ASSERT_TRUE(ts.serialize(&on, bytes));
  ASSERT_EQ(off_bytes.size(), bytes.size());
  size_t engage_at = 0;  // the one byte that differs
  for (size_t i = 0; i < bytes.size(); ++i) {
    if (bytes[i] != off_bytes[i]) engage_at = i;
  }
  ASSERT_EQ(bytes[engage_at], 1);
  std::vector<uint8_t> kind = bytes, boolean = bytes;
  kind[1] = 0x7f;  // not CDR_BE / CDR_LE / PL_CDR_*
  boolean[engage_at] = 2;
  for (const Path& path : kPaths) {
    Tally tally;
    msg::EStop out;
    EXPECT_TRUE(decode_exact(ts, path.of(ts), bytes.data(), bytes.size(), out, tally)) << path.name;
    EXPECT_TRUE(out.engage()) << path.name;
    EXPECT_FALSE(decode_exact(ts, path.of(ts), kind.data(), kind.size(), out, tally)) << path.name;
    EXPECT_FALSE(decode_exact(ts, path.of(ts), boolean.data(), boolean.size(), out, tally))
        << path.name;
  }
}

}  // namespace
}  // namespace mimic
