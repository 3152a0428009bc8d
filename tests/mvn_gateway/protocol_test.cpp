// The MVN parser and decoder against datagrams built from the specification (spec_encoder.hpp):
// every message type decodes, every malformed variant is dropped with its reason, split samples
// reassemble in and out of order, sample counters are tracked per character, and characters never
// overwrite each other.
#include <gtest/gtest.h>

#include <cmath>

#include "malformed_cases.hpp"
#include "mimic/mvn_gateway/body_pose.hpp"
#include "mimic/mvn_gateway/decoder.hpp"
#include "spec_encoder.hpp"

namespace mimic::mvn_gateway {
// readable test failures
void PrintTo(Decoder::Outcome o, std::ostream* os) { *os << to_string(o); }
void PrintTo(DropReason r, std::ostream* os) { *os << to_string(r); }

namespace {

using mvn_test::seg_values;
using Outcome = Decoder::Outcome;

constexpr int64_t kMs = 1'000'000;

Datagram parse_ok(const Bytes& b) {
  Datagram d;
  auto r = parse_datagram(b.data(), b.size(), Limits{}, d);
  EXPECT_TRUE(r.has_value()) << "dropped: " << (r ? "" : to_string(r.error()));
  return d;
}

// Feeds b to a fresh decoder; returns the result and checks that exactly one counter moved.
struct Fed {
  Decoder::Result result;
  DecoderCounters counters;
};
Fed feed_one(const Bytes& b, DecoderConfig cfg = {}) {
  Decoder sut(cfg);
  Fed f;
  f.result = sut.feed(b.data(), b.size(), 1, 1);
  f.counters = sut.counters();
  return f;
}

void expect_same(const SegmentQuat& s, int id, uint32_t k, int c = 0) {
  const auto v = seg_values(id, k, c);
  EXPECT_EQ(s.id, id);
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(s.position[static_cast<size_t>(i)], v.pos[i]) << "id " << id;
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(s.orientation[static_cast<size_t>(i)], v.quat[i]) << "id " << id;
}

// ---- every message type ---------------------------------------------------------------------

TEST(MvnProtocolTest, DecodesQuaternionPoseHeaderAndAll23Segments) {
  SpecDatagram d = quat_pose(4242, 3);
  d.time_code = 123456;
  d.reserved = 0xBEEF;  // reserved bytes are ignored
  const Datagram sut = parse_ok(d.bytes());
  EXPECT_EQ(sut.header.type, 0x02);
  EXPECT_EQ(sut.header.sample_counter, 4242u);
  EXPECT_EQ(sut.header.datagram_counter, 0x80);
  EXPECT_TRUE(sut.header.last());
  EXPECT_EQ(sut.header.index(), 0);
  EXPECT_EQ(sut.header.item_count, 23);
  EXPECT_EQ(sut.header.time_code_ms, 123456u);
  EXPECT_EQ(sut.header.character_id, 3);
  EXPECT_EQ(sut.header.body_segment_count, 23);
  EXPECT_EQ(sut.header.payload_size, 23 * 32);
  ASSERT_EQ(sut.payload.quaternion.size(), 23u);
  for (int id = 1; id <= 23; ++id)
    expect_same(sut.payload.quaternion[static_cast<size_t>(id - 1)], id, 4242, 3);
  EXPECT_EQ(d.bytes().size(), 760u) << "23 segments = 760-byte datagram (DESIGN.md)";
}

TEST(MvnProtocolTest, DecodesEulerPose) {
  SpecDatagram d;
  d.id = "MXTP01";
  d.item_size = 28;
  for (int id = 1; id <= 23; ++id) {
    be32(d.payload, static_cast<uint32_t>(id));
    bef(d.payload, 10.f * static_cast<float>(id));  // cm, Y up
    bef(d.payload, 1.5f);
    bef(d.payload, -2.f);
    bef(d.payload, 90.f);
    bef(d.payload, -45.f);
    bef(d.payload, static_cast<float>(id));
  }
  const Datagram sut = parse_ok(d.bytes());
  EXPECT_EQ(sut.header.type, 0x01);
  ASSERT_EQ(sut.payload.euler.size(), 23u);
  EXPECT_EQ(sut.payload.euler[6].id, 7);
  EXPECT_EQ(sut.payload.euler[6].position[0], 70.f);
  EXPECT_EQ(sut.payload.euler[6].rotation_deg[1], -45.f);
  EXPECT_EQ(sut.payload.euler[6].rotation_deg[2], 7.f);
}

TEST(MvnProtocolTest, DecodesPointPositions) {
  SpecDatagram d;
  d.id = "MXTP03";
  d.item_size = 16;
  for (int i = 0; i < 38; ++i) {
    be32(d.payload, static_cast<uint32_t>(256 + i));
    bef(d.payload, 0.1f * static_cast<float>(i));
    bef(d.payload, 1.f);
    bef(d.payload, 2.f);
  }
  const Datagram sut = parse_ok(d.bytes());
  ASSERT_EQ(sut.payload.points.size(), 38u);
  EXPECT_EQ(sut.payload.points[37].id, 256 + 37);
  EXPECT_FLOAT_EQ(sut.payload.points[37].position[0], 3.7f);
}

TEST(MvnProtocolTest, DecodesMetaDataTagsInBothStringForms) {
  const std::string text = "name:Operator One\nxmid:11AB23\ncolor:FF8000\nfuture_tag:x:y\n";
  SpecDatagram d;
  d.id = "MXTP12";
  d.item_size = 0;
  d.item_count = 1;
  d.payload.assign(text.begin(), text.end());
  const Datagram sut = parse_ok(d.bytes());
  ASSERT_EQ(sut.payload.meta_data.entries.size(), 4u);
  ASSERT_NE(sut.payload.meta_data.find("name"), nullptr);
  EXPECT_EQ(*sut.payload.meta_data.find("name"), "Operator One");
  EXPECT_EQ(*sut.payload.meta_data.find("xmid"), "11AB23");
  EXPECT_EQ(*sut.payload.meta_data.find("color"), "FF8000");
  EXPECT_EQ(*sut.payload.meta_data.find("future_tag"), "x:y")
      << "unknown tags are kept, value after the first ':'";

  SpecDatagram prefixed = d;  // the protocol's string form: int32 length first
  prefixed.payload.clear();
  bestr(prefixed.payload, text);
  const Datagram sut2 = parse_ok(prefixed.bytes());
  ASSERT_NE(sut2.payload.meta_data.find("name"), nullptr);
  EXPECT_EQ(*sut2.payload.meta_data.find("name"), "Operator One");
}

TEST(MvnProtocolTest, DecodesScalingSegmentsAndPoints) {
  SpecDatagram d;
  d.id = "MXTP13";
  d.item_size = 0;
  d.item_count = 0;
  d.payload = scaling_payload();
  const Datagram sut = parse_ok(d.bytes());
  ASSERT_EQ(sut.payload.scaling.segments.size(), 2u);
  EXPECT_EQ(sut.payload.scaling.segments[1].name, "L5");
  EXPECT_FLOAT_EQ(sut.payload.scaling.segments[1].origin[2], 1.05f);
  ASSERT_EQ(sut.payload.scaling.points.size(), 1u);
  EXPECT_EQ(sut.payload.scaling.points[0].segment_id, 1);
  EXPECT_EQ(sut.payload.scaling.points[0].point_id, 13);
  EXPECT_EQ(sut.payload.scaling.points[0].name, "pSacrum");
  EXPECT_EQ(sut.payload.scaling.points[0].flags, 5u);
}

TEST(MvnProtocolTest, DecodesJointAngles) {
  SpecDatagram d;
  d.id = "MXTP20";
  d.item_size = 20;
  for (int j = 0; j < 22; ++j) {
    be32(d.payload, static_cast<uint32_t>(256 * (j + 1) + 2));  // parent point
    be32(d.payload, static_cast<uint32_t>(256 * (j + 2) + 1));  // child point
    bef(d.payload, 1.f * static_cast<float>(j));
    bef(d.payload, -5.f);
    bef(d.payload, 30.f);
  }
  const Datagram sut = parse_ok(d.bytes());
  ASSERT_EQ(sut.payload.joint_angles.size(), 22u);
  EXPECT_EQ(sut.payload.joint_angles[0].parent_point_id, 258);  // 256 * 1 + 2
  EXPECT_EQ(sut.payload.joint_angles[21].child_point_id, 256 * 23 + 1);
  EXPECT_EQ(sut.payload.joint_angles[21].rotation_deg[0], 21.f);
}

TEST(MvnProtocolTest, DecodesCentreOfMassShortAndLongForm) {
  SpecDatagram d;
  d.id = "MXTP24";
  d.item_size = 0;
  d.item_count = 1;
  bef(d.payload, 0.1f);
  bef(d.payload, -0.2f);
  bef(d.payload, 0.9f);
  Datagram sut = parse_ok(d.bytes());
  EXPECT_FLOAT_EQ(sut.payload.center_of_mass.position[2], 0.9f);
  EXPECT_FALSE(sut.payload.center_of_mass.has_derivatives);
  for (int i = 0; i < 6; ++i) bef(d.payload, static_cast<float>(i));
  sut = parse_ok(d.bytes());
  EXPECT_TRUE(sut.payload.center_of_mass.has_derivatives);
  EXPECT_EQ(sut.payload.center_of_mass.velocity[1], 1.f);
  EXPECT_EQ(sut.payload.center_of_mass.acceleration[2], 5.f);
}

TEST(MvnProtocolTest, DecodesTimeCodeInBothStringForms) {
  SpecDatagram d;
  d.id = "MXTP25";
  d.item_size = 0;
  d.item_count = 1;
  const std::string tc = "01:02:03.456";
  d.payload.assign(tc.begin(), tc.end());
  Datagram sut = parse_ok(d.bytes());
  EXPECT_EQ(sut.payload.time_code.text, tc);
  EXPECT_EQ(sut.payload.time_code.ms_of_day, ((1u * 60 + 2) * 60 + 3) * 1000 + 456);
  d.payload.clear();
  bestr(d.payload, tc);
  sut = parse_ok(d.bytes());
  EXPECT_EQ(sut.payload.time_code.text, tc);
}

TEST(MvnProtocolTest, LowercaseHexTypeDigitsAreAccepted) {
  SpecDatagram d;
  d.id = "MXTP2a";  // 0x2A: a valid hex type this parser does not decode
  d.item_size = 0;
  d.payload = Bytes(8, 0);
  Datagram out;
  ASSERT_TRUE(parse_datagram(d.bytes().data(), d.bytes().size(), Limits{}, out));
  EXPECT_EQ(out.header.type, 0x2A);
}

// ---- the decoder on every type ----------------------------------------------------------------

TEST(MvnDecoderTest, EmitsOnlyQuaternionPosesAndKeepsOtherTypesPerCharacter) {
  Decoder sut;
  SpecDatagram com;
  com.id = "MXTP24";
  com.character = 2;
  com.item_size = 0;
  com.item_count = 1;
  bef(com.payload, 1.f);
  bef(com.payload, 2.f);
  bef(com.payload, 3.f);
  auto b = com.bytes();
  EXPECT_EQ(sut.feed(b.data(), b.size(), 1, 1).outcome, Outcome::message);
  SpecDatagram meta;
  meta.id = "MXTP12";
  meta.character = 2;
  meta.item_size = 0;
  const std::string text = "name:alice\n";
  meta.payload.assign(text.begin(), text.end());
  b = meta.bytes();
  EXPECT_EQ(sut.feed(b.data(), b.size(), 1, 1).outcome, Outcome::message);
  b = quat_pose(7, 2).bytes();
  EXPECT_EQ(sut.feed(b.data(), b.size(), 55, 1).outcome, Outcome::pose);
  EXPECT_EQ(sut.pose().character_id, 2);
  EXPECT_EQ(sut.pose().receive_stamp_ns, 55);
  const CharacterState* c = sut.character(2);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->name, "alice");
  ASSERT_EQ(c->last.count(0x24), 1u);
  EXPECT_EQ(c->last.at(0x24).center_of_mass.position[1], 2.f);
  EXPECT_EQ(sut.character(0), nullptr) << "no other character was created";
  EXPECT_EQ(sut.counters().samples, 1u);
  EXPECT_EQ(sut.counters().messages, 2u);
}

TEST(MvnDecoderTest, UnknownTypeIsSkippedByPayloadSizeAndCounted) {
  SpecDatagram d;
  d.id = "MXTP21";  // linear segment kinematics: a real type this gateway does not decode
  d.item_size = 40;
  d.payload = Bytes(23 * 40, 0x7F);  // payload content is never looked at
  const Fed f = feed_one(d.bytes());
  EXPECT_EQ(f.result.outcome, Outcome::skipped);
  EXPECT_EQ(f.counters.unknown_type, 1u);
  EXPECT_EQ(f.counters.dropped_total(), 0u);
}

TEST(MvnDecoderTest, PropsAndFingersAreSeparatedFromTheBody) {
  Decoder sut;
  const auto b = quat_pose(1, 0, 2, 40).bytes();  // 23 + 2 + 40 = 65 items, 2104 bytes
  ASSERT_EQ(sut.feed(b.data(), b.size(), 1, 1).outcome, Outcome::pose);
  const PoseSample& p = sut.pose();
  ASSERT_EQ(p.segments.size(), 23u);
  ASSERT_EQ(p.props.size(), 2u);
  ASSERT_EQ(p.fingers.size(), 40u);
  expect_same(p.segments[22], 23, 1);
  expect_same(p.props[0], 24, 1);
  expect_same(p.props[1], 25, 1);
  expect_same(p.fingers[0], 26, 1);  // left carpus = 23 + prop count + 1
  expect_same(p.fingers[39], 65, 1);
}

TEST(MvnDecoderTest, LegacyHeaderWithoutCountsIsA23SegmentBody) {
  SpecDatagram d = quat_pose(3);
  d.body = 0;  // senders older than MVN 2019 leave the count bytes 0
  Decoder sut;
  const auto b = d.bytes();
  ASSERT_EQ(sut.feed(b.data(), b.size(), 1, 1).outcome, Outcome::pose);
  EXPECT_EQ(sut.pose().segments.size(), 23u);
}

// ---- malformed datagrams: dropped, counted by reason, never trusted -------------------------

class MvnMalformedTest : public testing::TestWithParam<Malformed> {};

TEST_P(MvnMalformedTest, IsDroppedWithItsReasonAndNothingElse) {
  const Malformed& m = GetParam();
  const Fed f = feed_one(m.bytes);
  EXPECT_EQ(f.result.outcome, Outcome::dropped);
  EXPECT_EQ(to_string(f.result.reason), std::string(to_string(m.reason)));
  EXPECT_EQ(f.counters.dropped_of(m.reason), 1u);
  EXPECT_EQ(f.counters.dropped_total(), 1u);
  EXPECT_EQ(f.counters.samples + f.counters.messages, 0u);
}

INSTANTIATE_TEST_SUITE_P(Variants, MvnMalformedTest, testing::ValuesIn(malformed_cases()),
                         [](const testing::TestParamInfo<Malformed>& i) {
                           return std::string(i.param.name);
                         });

TEST(MvnDecoderTest, AfterADroppedDatagramTheNextValidOneStillDecodes) {
  Decoder sut;
  auto bad = with_float(quat_pose(1), 0, 0, mvn_test::kNaN).bytes();
  EXPECT_EQ(sut.feed(bad.data(), bad.size(), 1, 1).outcome, Outcome::dropped);
  const auto good = quat_pose(1).bytes();
  EXPECT_EQ(sut.feed(good.data(), good.size(), 1, 1).outcome, Outcome::pose)
      << "a dropped datagram does not mark its sample counter as seen";
}

// ---- reassembly -------------------------------------------------------------------------------

// Sample k of character c split into parts of the given sizes (items).
std::vector<Bytes> split(uint32_t k, std::vector<int> sizes, uint8_t c = 0, uint8_t props = 0) {
  std::vector<Bytes> out;
  int first = 1;
  for (size_t i = 0; i < sizes.size(); ++i) {
    SpecDatagram d = quat_pose(k, c, props);
    d.datagram_counter = static_cast<uint8_t>(i | (i + 1 == sizes.size() ? 0x80 : 0));
    d.payload = quat_items(first, first + sizes[i] - 1, k, c);
    first += sizes[i];
    out.push_back(d.bytes());
  }
  return out;
}

Outcome feed(Decoder& sut, const Bytes& b, int64_t mono_ns = 1) {
  return sut.feed(b.data(), b.size(), 100, mono_ns).outcome;
}

TEST(MvnReassemblyTest, ThreePartsInOrder) {
  Decoder sut;
  const auto parts = split(5, {10, 10, 3});
  EXPECT_EQ(feed(sut, parts[0]), Outcome::partial);
  EXPECT_EQ(feed(sut, parts[1]), Outcome::partial);
  ASSERT_EQ(feed(sut, parts[2]), Outcome::pose);
  ASSERT_EQ(sut.pose().segments.size(), 23u);
  for (int id = 1; id <= 23; ++id)
    expect_same(sut.pose().segments[static_cast<size_t>(id - 1)], id, 5);
  EXPECT_EQ(sut.pose().datagrams, 3);
  EXPECT_EQ(sut.counters().split_samples, 1u);
  EXPECT_EQ(sut.pending(), 0u);
}

TEST(MvnReassemblyTest, PartsOutOfOrderIncludingTheLastOneFirst) {
  for (const std::vector<size_t>& order : {std::vector<size_t>{2, 0, 1}, {1, 2, 0}, {0, 2, 1}}) {
    Decoder sut;
    const auto parts = split(9, {8, 8, 7});
    EXPECT_EQ(feed(sut, parts[order[0]]), Outcome::partial);
    EXPECT_EQ(feed(sut, parts[order[1]]), Outcome::partial);
    ASSERT_EQ(feed(sut, parts[order[2]]), Outcome::pose) << order[0] << order[1] << order[2];
    for (int id = 1; id <= 23; ++id)
      expect_same(sut.pose().segments[static_cast<size_t>(id - 1)], id, 9);
  }
}

TEST(MvnReassemblyTest, TwentyThreePartsOfOneSegmentEach) {
  Decoder sut;
  const auto parts = split(1, std::vector<int>(23, 1));
  for (size_t i = 22; i > 0; --i) EXPECT_EQ(feed(sut, parts[i]), Outcome::partial);  // reversed
  ASSERT_EQ(feed(sut, parts[0]), Outcome::pose);
  EXPECT_EQ(sut.pose().segments.size(), 23u);
}

TEST(MvnReassemblyTest, DuplicatePartIsDropped) {
  Decoder sut;
  const auto parts = split(5, {12, 11});
  EXPECT_EQ(feed(sut, parts[0]), Outcome::partial);
  EXPECT_EQ(feed(sut, parts[0]), Outcome::dropped);
  EXPECT_EQ(sut.counters().dropped_of(DropReason::duplicate_datagram), 1u);
  EXPECT_EQ(feed(sut, parts[1]), Outcome::pose) << "the sample still completes";
}

TEST(MvnReassemblyTest, PartOfAFinishedSampleIsADuplicateNotANewSample) {
  Decoder sut;
  const auto parts = split(5, {12, 11});
  feed(sut, parts[0]);
  ASSERT_EQ(feed(sut, parts[1]), Outcome::pose);
  EXPECT_EQ(feed(sut, parts[0]), Outcome::dropped);
  EXPECT_EQ(sut.counters().dropped_of(DropReason::duplicate_datagram), 1u);
  EXPECT_EQ(sut.pending(), 0u) << "nothing left waiting to time out";
}

TEST(MvnReassemblyTest, MissingPartTimesOutAsIncomplete) {
  DecoderConfig cfg;
  cfg.reassembly_timeout_ns = 100 * kMs;
  Decoder sut(cfg);
  const auto parts = split(5, {8, 8, 7});
  EXPECT_EQ(feed(sut, parts[0], 0), Outcome::partial);
  EXPECT_EQ(feed(sut, parts[2], 10 * kMs), Outcome::partial);
  sut.expire(50 * kMs);
  EXPECT_EQ(sut.pending(), 1u);
  sut.expire(101 * kMs);
  EXPECT_EQ(sut.pending(), 0u);
  EXPECT_EQ(sut.counters().dropped_of(DropReason::incomplete), 1u);
  EXPECT_EQ(feed(sut, parts[1], 102 * kMs), Outcome::partial)
      << "a straggler starts over, never completes a stale sample";
}

TEST(MvnReassemblyTest, PartsDisagreeingOnTimeCodeAreInconsistent) {
  Decoder sut;
  auto parts = split(5, {12, 11});
  SpecDatagram d = quat_pose(5);
  d.time_code += 1;
  d.datagram_counter = 0x81;
  d.payload = quat_items(13, 23, 5);
  feed(sut, parts[0]);
  const auto b = d.bytes();
  EXPECT_EQ(feed(sut, b), Outcome::dropped);
  EXPECT_EQ(sut.counters().dropped_of(DropReason::inconsistent_parts), 1u);
}

TEST(MvnReassemblyTest, TwoDifferentLastPartsAreABadDatagramCounter) {
  Decoder sut;
  auto parts = split(5, {8, 8, 7});
  SpecDatagram d = quat_pose(5);
  d.datagram_counter = 0x81;  // part 1 flagged last, then part 2 flagged last
  d.payload = quat_items(9, 16, 5);
  const auto b = d.bytes();
  EXPECT_EQ(feed(sut, b), Outcome::partial);
  EXPECT_EQ(feed(sut, parts[2]), Outcome::dropped);
  EXPECT_EQ(sut.counters().dropped_of(DropReason::bad_datagram_counter), 1u);
}

TEST(MvnReassemblyTest, PartsThatDoNotAddUpToTheBodyAreAnItemCountMismatch) {
  Decoder sut;
  const auto parts = split(5, {10, 10});  // 20 of 23 segments, but flagged complete
  feed(sut, parts[0]);
  EXPECT_EQ(feed(sut, parts[1]), Outcome::dropped);
  EXPECT_EQ(sut.counters().dropped_of(DropReason::item_count_mismatch), 1u);
}

TEST(MvnReassemblyTest, SegmentRepeatedAcrossPartsIsABadSegmentId) {
  Decoder sut;
  SpecDatagram a = quat_pose(5), b = quat_pose(5);
  a.datagram_counter = 0x00;
  a.payload = quat_items(1, 12, 5);
  b.datagram_counter = 0x81;
  b.payload = quat_items(12, 22, 5);  // 12 again, 23 missing: 23 items, one repeated
  feed(sut, a.bytes());
  EXPECT_EQ(feed(sut, b.bytes()), Outcome::dropped);
  EXPECT_EQ(sut.counters().dropped_of(DropReason::bad_segment_id), 1u);
}

TEST(MvnReassemblyTest, PendingTableIsBoundedAndEvictsTheOldest) {
  DecoderConfig cfg;
  cfg.max_pending = 4;
  Decoder sut(cfg);
  for (uint32_t k = 0; k < 6; ++k) feed(sut, split(k, {12, 11})[0], static_cast<int64_t>(k) * kMs);
  EXPECT_EQ(sut.pending(), 4u);
  EXPECT_EQ(sut.counters().dropped_of(DropReason::too_many_pending), 2u);
  EXPECT_EQ(feed(sut, split(5, {12, 11})[1], 7 * kMs), Outcome::pose) << "the newest survive";
  EXPECT_EQ(feed(sut, split(0, {12, 11})[1], 8 * kMs), Outcome::partial)
      << "the oldest was evicted";
}

// ---- sample counters ----------------------------------------------------------------------------

TEST(MvnSequenceTest, CountsDuplicatesGapsAndOutOfOrder) {
  Decoder sut;
  auto f = [&](uint32_t k) { return feed(sut, quat_pose(k).bytes()); };
  EXPECT_EQ(f(0), Outcome::pose);
  EXPECT_EQ(f(1), Outcome::pose);
  EXPECT_EQ(f(2), Outcome::pose);
  EXPECT_EQ(f(2), Outcome::duplicate);
  EXPECT_EQ(f(5), Outcome::pose);  // 3 and 4 missing
  EXPECT_EQ(sut.counters().gaps, 2u);
  EXPECT_EQ(f(4), Outcome::late) << "older than the newest: not emitted";
  EXPECT_EQ(sut.counters().gaps, 1u) << "a late sample fills its gap";
  EXPECT_EQ(f(4), Outcome::duplicate);
  EXPECT_EQ(f(3), Outcome::late);
  EXPECT_EQ(f(6), Outcome::pose);
  const auto& c = sut.counters();
  EXPECT_EQ(c.samples, 5u);
  EXPECT_EQ(c.duplicates, 2u);
  EXPECT_EQ(c.out_of_order, 2u);
  EXPECT_EQ(c.gaps, 0u);
  EXPECT_EQ(c.dropped_total(), 0u);
}

TEST(MvnSequenceTest, LargeJumpBackIsASenderRestart) {
  Decoder sut;
  for (uint32_t k = 5000; k < 5010; ++k) feed(sut, quat_pose(k).bytes());
  EXPECT_EQ(feed(sut, quat_pose(0).bytes()), Outcome::pose) << "MVN restarted its counter";
  EXPECT_EQ(feed(sut, quat_pose(1).bytes()), Outcome::pose);
  EXPECT_EQ(sut.counters().restarts, 1u);
  EXPECT_EQ(sut.counters().out_of_order, 0u);
  EXPECT_EQ(sut.counters().gaps, 0u);
}

TEST(MvnSequenceTest, CounterWrapAroundIsContinuous) {
  Decoder sut;
  for (uint32_t k : {0xFFFFFFFEu, 0xFFFFFFFFu, 0u, 1u})
    EXPECT_EQ(feed(sut, quat_pose(k).bytes()), Outcome::pose);
  EXPECT_EQ(sut.counters().gaps, 0u);
  EXPECT_EQ(sut.counters().restarts, 0u);
}

TEST(MvnSequenceTest, EachCharacterHasItsOwnCounter) {
  Decoder sut;
  for (uint32_t k = 0; k < 10; ++k) {
    EXPECT_EQ(feed(sut, quat_pose(100 + k, 0).bytes()), Outcome::pose);
    EXPECT_EQ(feed(sut, quat_pose(7 + k, 1).bytes()), Outcome::pose);
    EXPECT_EQ(feed(sut, quat_pose(100 + k, 2).bytes()), Outcome::pose)
        << "same counter, other suit: not a duplicate";
  }
  EXPECT_EQ(sut.counters().gaps + sut.counters().duplicates + sut.counters().out_of_order, 0u);
  EXPECT_EQ(sut.characters(), (std::vector<uint8_t>{0, 1, 2}));
}

// ---- characters never overwrite each other -----------------------------------------------------

TEST(MvnCharacterTest, TwoAvatarsInterleavedSplitSamplesStayApart) {
  Decoder sut;
  // the same sample counter for both suits; character 0 carries 2 props, character 1 none
  const auto a = split(77, {9, 9, 7}, 0, 2);  // 25 items
  const auto b = split(77, {9, 9, 5}, 1, 0);  // 23 items
  EXPECT_EQ(feed(sut, a[0]), Outcome::partial);
  EXPECT_EQ(feed(sut, b[1]), Outcome::partial);
  EXPECT_EQ(feed(sut, a[2]), Outcome::partial);
  EXPECT_EQ(feed(sut, b[0]), Outcome::partial);
  ASSERT_EQ(feed(sut, b[2]), Outcome::pose);
  {
    const PoseSample& p = sut.pose();
    EXPECT_EQ(p.character_id, 1);
    ASSERT_EQ(p.segments.size(), 23u);
    EXPECT_TRUE(p.props.empty()) << "character 0's props never land on character 1";
    for (int id = 1; id <= 23; ++id)
      expect_same(p.segments[static_cast<size_t>(id - 1)], id, 77, 1);
  }
  ASSERT_EQ(feed(sut, a[1]), Outcome::pose);
  {
    const PoseSample& p = sut.pose();
    EXPECT_EQ(p.character_id, 0);
    ASSERT_EQ(p.segments.size(), 23u);
    ASSERT_EQ(p.props.size(), 2u);
    for (int id = 1; id <= 23; ++id)
      expect_same(p.segments[static_cast<size_t>(id - 1)], id, 77, 0);
    expect_same(p.props[1], 25, 77, 0);
  }
  EXPECT_EQ(sut.character(0)->samples, 1u);
  EXPECT_EQ(sut.character(1)->samples, 1u);
}

TEST(MvnCharacterTest, AnotherSuitsDatagramNeverCompletesThisSuitsSample) {
  Decoder sut;
  const auto a = split(3, {12, 11}, 0);
  const auto b = split(3, {12, 11}, 1);
  EXPECT_EQ(feed(sut, a[0]), Outcome::partial);
  EXPECT_EQ(feed(sut, b[1]), Outcome::partial)
      << "character 1's last part does not finish character 0's sample";
  EXPECT_EQ(sut.pending(), 2u);
  EXPECT_EQ(sut.counters().samples, 0u);
}

// ---- BodyPose ---------------------------------------------------------------------------------

TEST(MvnBodyPoseTest, ConvertsUnitsFrameAndStamps) {
  Decoder sut;
  const auto b = quat_pose(12, 4, 1).bytes();
  ASSERT_EQ(sut.feed(b.data(), b.size(), 1'700'000'000'123'456'789LL, 1).outcome, Outcome::pose);
  msg::BodyPose m;
  to_body_pose(sut.pose(), 0.01, m);  // centimetres on the wire
  EXPECT_EQ(m.header().source_stamp_ns(), 1'700'000'000'123'456'789LL);
  EXPECT_EQ(m.header().frame_id(), "mvn_world");
  EXPECT_EQ(m.character_id(), 4u);
  EXPECT_EQ(m.sample_counter(), 12u);
  EXPECT_EQ(m.time_code_ms(), 1000u + 12 * 8);
  ASSERT_EQ(m.segments().size(), 23u);
  ASSERT_EQ(m.props().size(), 1u);
  EXPECT_EQ(m.props()[0].id(), 24u);
  const auto v = seg_values(5, 12, 4);
  const auto& s = m.segments()[4];
  EXPECT_EQ(s.id(), 5u);
  EXPECT_NEAR(s.position().z(), 0.01 * v.pos[2], 1e-12);
  const double n = std::sqrt(
      s.orientation().w() * s.orientation().w() + s.orientation().x() * s.orientation().x() +
      s.orientation().y() * s.orientation().y() + s.orientation().z() * s.orientation().z());
  EXPECT_NEAR(n, 1.0, 1e-15);
  EXPECT_NEAR(s.orientation().w(), v.quat[0], 1e-6);
  EXPECT_NEAR(s.orientation().x(), v.quat[1], 1e-6);
}

}  // namespace
}  // namespace mimic::mvn_gateway
