// headset_gateway logic: frame conversions (hand-computed cases), the datagram codec and the
// stream validation (sizes, magic, NaN, norms, sequence numbers, staleness). No DDS, no sleeps.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mimic/headset_gateway/frames.hpp"
#include "mimic/headset_gateway/openhmd_headset.hpp"
#include "mimic/headset_gateway/packet.hpp"
#include "mimic/headset_gateway/pose_stream.hpp"

namespace mimic::headset_gateway {
namespace {

constexpr double kPi = 3.14159265358979323846;
const double kS45 = std::sqrt(0.5);  // sin 45 deg = cos 45 deg

void expect_quat(const Quat& q, double w, double x, double y, double z, double tol = 1e-9) {
  EXPECT_NEAR(q.w, w, tol);
  EXPECT_NEAR(q.x, x, tol);
  EXPECT_NEAR(q.y, y, tol);
  EXPECT_NEAR(q.z, z, tol);
}
void expect_vec(const Vec3& v, double x, double y, double z, double tol = 1e-9) {
  EXPECT_NEAR(v.x, x, tol);
  EXPECT_NEAR(v.y, y, tol);
  EXPECT_NEAR(v.z, z, tol);
}

// ---- frames: OpenHMD (x right, y up, -z forward; quaternion x,y,z,w) -> operator ----

TEST(FramesTest, OpenHmdIdentityIsOperatorIdentity) {
  const float xyzw[4] = {0, 0, 0, 1};
  expect_quat(openhmd_rotation_to_operator(xyzw), 1, 0, 0, 0);
}

TEST(FramesTest, OpenHmdYawLeftAboutUpIsYawLeftAboutOperatorZ) {
  // +90 deg about OpenHMD +y (up), right-handed: the head turns left.
  const float xyzw[4] = {0, static_cast<float>(kS45), 0, static_cast<float>(kS45)};
  const Quat q = openhmd_rotation_to_operator(xyzw);
  expect_quat(q, kS45, 0, 0, kS45, 1e-6);
  expect_vec(rotate(q, {1, 0, 0}), 0, 1, 0, 1e-6);  // forward now points left
}

TEST(FramesTest, OpenHmdPitchUpAboutRightIsNegativeRotationAboutOperatorY) {
  // +90 deg about OpenHMD +x (right): forward (-z) turns to +y, the head looks up.
  const float xyzw[4] = {static_cast<float>(kS45), 0, 0, static_cast<float>(kS45)};
  const Quat q = openhmd_rotation_to_operator(xyzw);
  expect_quat(q, kS45, 0, -kS45, 0, 1e-6);
  expect_vec(rotate(q, {1, 0, 0}), 0, 0, 1, 1e-6);  // forward now points up
}

TEST(FramesTest, OpenHmdRollAboutBackwardAxisIsNegativeRollAboutOperatorX) {
  // +90 deg about OpenHMD +z (backward): right (+x) turns to up, the right ear goes up.
  const float xyzw[4] = {0, 0, static_cast<float>(kS45), static_cast<float>(kS45)};
  const Quat q = openhmd_rotation_to_operator(xyzw);
  expect_quat(q, kS45, -kS45, 0, 0, 1e-6);
  expect_vec(rotate(q, {0, -1, 0}), 0, 0, 1, 1e-6);  // the right side now points up
}

TEST(FramesTest, OpenHmdComposedYawAndPitchPointsForwardAxisLeftAndUp) {
  // Yaw left 90 then pitch up 45 (body axes), built in OpenHMD's frame.
  const Quat q_ohmd = multiply(axis_angle(0, 1, 0, kPi / 2), axis_angle(1, 0, 0, kPi / 4));
  expect_vec(rotate(q_ohmd, {0, 0, -1}), -kS45, kS45, 0, 1e-9);  // OpenHMD: left (-x) and up (+y)
  const float xyzw[4] = {static_cast<float>(q_ohmd.x), static_cast<float>(q_ohmd.y),
                         static_cast<float>(q_ohmd.z), static_cast<float>(q_ohmd.w)};
  expect_vec(rotate(openhmd_rotation_to_operator(xyzw), {1, 0, 0}), 0, kS45, kS45, 1e-6);
}

TEST(FramesTest, OpenHmdPositionRightUpBackIsOperatorRightUpBack) {
  // 1 m right, 2 m up, 3 m back -> x forward -3, y left -1, z up 2.
  const float xyz[3] = {1, 2, 3};
  expect_vec(openhmd_position_to_operator(xyz), -3, -1, 2);
}

TEST(FramesTest, UnityYawRightIsNegativeYawAboutOperatorZ) {
  // Unity is left-handed: +90 about +y turns the head to the right.
  const Quat q = to_operator(Quat{kS45, 0, kS45, 0}, SourceFrame::unity);
  expect_quat(q, kS45, 0, 0, -kS45);
  expect_vec(rotate(q, {1, 0, 0}), 0, -1, 0, 1e-9);  // forward now points right
}

TEST(FramesTest, UnityPitchAboutRightLooksDown) {
  // Unity: +90 about +x (right) tilts forward (+z) to -y: the head looks down.
  const Quat q = to_operator(Quat{kS45, kS45, 0, 0}, SourceFrame::unity);
  expect_vec(rotate(q, {1, 0, 0}), 0, 0, -1, 1e-9);
}

TEST(FramesTest, UnityPositionForwardRightUp) {
  // Unity (x right, y up, z forward): 1 right, 2 up, 3 forward.
  expect_vec(to_operator(Vec3{1, 2, 3}, SourceFrame::unity), 3, -1, 2);
}

TEST(FramesTest, FromOperatorInvertsToOperatorForEveryFrame) {
  const Quat q = multiply(axis_angle(0, 0, 1, 0.7), axis_angle(0, 1, 0, -0.3));
  const Vec3 p{0.1, -0.2, 1.6};
  for (auto f : {SourceFrame::operator_, SourceFrame::openxr, SourceFrame::unity}) {
    SCOPED_TRACE(to_string(f));
    const Quat back = to_operator(from_operator(q, f), f);
    expect_quat(back, q.w, q.x, q.y, q.z);
    const Vec3 pb = to_operator(from_operator(p, f), f);
    expect_vec(pb, p.x, p.y, p.z);
  }
}

TEST(FramesTest, ConvertedRotationAgreesWithConvertedVectors) {
  // For every frame, rotating a vector then converting equals converting both then rotating.
  const Quat q_src = multiply(axis_angle(0, 1, 0, 0.9), axis_angle(1, 0, 0, 0.4));
  const Vec3 v{0.3, -0.5, 0.8};
  for (auto f : {SourceFrame::openxr, SourceFrame::unity}) {
    SCOPED_TRACE(to_string(f));
    const Vec3 a = to_operator(rotate(q_src, v), f);
    const Vec3 b = rotate(to_operator(q_src, f), to_operator(v, f));
    expect_vec(b, a.x, a.y, a.z);
  }
}

// ---- packet codec ----

Packet sample_packet(uint32_t seq, bool position = false) {
  Packet p;
  p.sequence = seq;
  p.timestamp_ns = 1'700'000'000'123'456'789LL;
  p.frame = SourceFrame::openxr;
  p.orientation_wxyz = {0.5f, -0.5f, 0.5f, -0.5f};
  p.has_position = position;
  p.position_xyz = {0.25f, 1.5f, -2.0f};
  return p;
}

TEST(PacketTest, EncodesTheDocumentedLittleEndianLayout) {
  const auto b = encode_packet(sample_packet(0x01020304));
  ASSERT_EQ(b.size(), kPacketSize);
  EXPECT_EQ(std::string(b.begin(), b.begin() + 4), "MIMH");
  EXPECT_EQ(b[4], 1);  // version
  EXPECT_EQ(b[5], 0);  // flags
  EXPECT_EQ(b[6], 1);  // frame openxr
  EXPECT_EQ(b[7], 0);
  EXPECT_EQ(b[8], 0x04);  // sequence, little endian
  EXPECT_EQ(b[11], 0x01);
  // w = 0.5f = 0x3F000000, little endian at offset 20
  EXPECT_EQ(b[20], 0x00);
  EXPECT_EQ(b[23], 0x3F);
  // x = -0.5f = 0xBF000000 at offset 24
  EXPECT_EQ(b[27], 0xBF);
  EXPECT_EQ(encode_packet(sample_packet(1, true)).size(), kPacketSizeWithPosition);
}

TEST(PacketTest, RoundTripsWithAndWithoutPosition) {
  for (bool pos : {false, true}) {
    const Packet in = sample_packet(77, pos);
    const auto out = decode_packet(encode_packet(in));
    ASSERT_TRUE(out.has_value());
    EXPECT_EQ(out->sequence, 77u);
    EXPECT_EQ(out->timestamp_ns, in.timestamp_ns);
    EXPECT_EQ(out->frame, SourceFrame::openxr);
    EXPECT_EQ(out->orientation_wxyz, in.orientation_wxyz);
    EXPECT_EQ(out->has_position, pos);
    if (pos) {
      EXPECT_EQ(out->position_xyz, in.position_xyz);
    }
  }
}

PacketError decode_error(std::vector<uint8_t> b) {
  const auto r = decode_packet(b);
  EXPECT_FALSE(r.has_value());
  return r ? PacketError::kSize : r.error();  // value irrelevant when the expectation failed
}

TEST(PacketTest, RejectsEveryMalformation) {
  const auto good = encode_packet(sample_packet(5));
  const auto good_pos = encode_packet(sample_packet(5, true));
  EXPECT_EQ(decode_error({}), PacketError::kSize);
  EXPECT_EQ(decode_error({good.begin(), good.begin() + 7}), PacketError::kSize);
  EXPECT_EQ(decode_error({good.begin(), good.end() - 1}), PacketError::kSize);
  auto longer = good;
  longer.push_back(0);
  EXPECT_EQ(decode_error(longer), PacketError::kSize);
  // position flag set but only 36 bytes, and 48 bytes without the flag
  auto flag_short = good;
  flag_short[5] = kFlagPosition;
  EXPECT_EQ(decode_error(flag_short), PacketError::kSize);
  auto noflag_long = good_pos;
  noflag_long[5] = 0;
  EXPECT_EQ(decode_error(noflag_long), PacketError::kSize);
  auto magic = good;
  magic[0] = 'X';
  EXPECT_EQ(decode_error(magic), PacketError::kMagic);
  auto version = good;
  version[4] = 2;
  EXPECT_EQ(decode_error(version), PacketError::kVersion);
  auto flags = good;
  flags[5] = 0x80;
  EXPECT_EQ(decode_error(flags), PacketError::kHeader);
  auto frame = good;
  frame[6] = 3;
  EXPECT_EQ(decode_error(frame), PacketError::kHeader);
  auto reserved = good;
  reserved[7] = 1;
  EXPECT_EQ(decode_error(reserved), PacketError::kHeader);
  Packet nan = sample_packet(5);
  nan.orientation_wxyz[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(decode_error(encode_packet(nan)), PacketError::kNonFinite);
  Packet inf = sample_packet(5, true);
  inf.position_xyz[1] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(decode_error(encode_packet(inf)), PacketError::kNonFinite);
}

// ---- stream validation ----

constexpr int64_t kT0 = 1'000'000'000;  // monotonic ns
constexpr int64_t kMs = 1'000'000;

class PoseStreamTest : public testing::Test {
 protected:
  std::optional<HeadSample> feed(const Packet& p, int64_t t_mono) {
    const auto b = encode_packet(p);
    return sut.on_datagram(b, 5'000 + t_mono, t_mono);
  }
  static Packet pkt(uint32_t seq, std::array<float, 4> wxyz = {1, 0, 0, 0}) {
    Packet p;
    p.sequence = seq;
    p.orientation_wxyz = wxyz;
    return p;
  }
  PoseStream sut{PoseStreamOptions{}};
};

TEST_F(PoseStreamTest, AcceptsAValidPacketAndConvertsItsFrame) {
  Packet p = pkt(1, {static_cast<float>(kS45), 0, static_cast<float>(kS45), 0});
  p.frame = SourceFrame::openxr;  // yaw left about OpenXR +y
  p.has_position = true;
  p.position_xyz = {0, 1.7f, 0};
  const auto s = feed(p, kT0);
  ASSERT_TRUE(s.has_value());
  expect_quat(s->orientation, kS45, 0, 0, kS45, 1e-6);
  EXPECT_TRUE(s->position_valid);
  expect_vec(s->position, 0, 0, 1.7, 1e-6);
  EXPECT_EQ(s->source_stamp_ns, 5'000 + kT0) << "receive stamp by default";
  EXPECT_EQ(sut.counters().accepted, 1u);
  EXPECT_FALSE(sut.stale(kT0));
}

TEST_F(PoseStreamTest, UsesTheSenderStampOnlyWhenConfiguredAndPresent) {
  PoseStreamOptions o;
  o.use_sender_stamp = true;
  PoseStream s(o);
  Packet p = pkt(1);
  p.timestamp_ns = 42;
  EXPECT_EQ(s.on_datagram(encode_packet(p), 99, kT0)->source_stamp_ns, 42);
  p.sequence = 2;
  p.timestamp_ns = 0;
  EXPECT_EQ(s.on_datagram(encode_packet(p), 99, kT0 + kMs)->source_stamp_ns, 99);
}

TEST_F(PoseStreamTest, NormalisesWithinToleranceAndDropsBeyond) {
  const auto s = feed(pkt(1, {1.005f, 0, 0, 0}), kT0);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(norm(s->orientation), 1.0, 1e-12);
  EXPECT_EQ(sut.counters().normalised, 1u);
  EXPECT_FALSE(feed(pkt(2, {1.02f, 0, 0, 0}), kT0 + kMs).has_value());
  EXPECT_FALSE(feed(pkt(3, {0, 0, 0, 0}), kT0 + 2 * kMs).has_value());
  EXPECT_FALSE(feed(pkt(4, {0.5f, 0.5f, 0, 0}), kT0 + 3 * kMs).has_value());
  EXPECT_EQ(sut.counters().non_unit, 3u);
  EXPECT_EQ(sut.counters().accepted, 1u);
  EXPECT_EQ(sut.last_rejected_mono_ns(), kT0 + 3 * kMs);
}

TEST_F(PoseStreamTest, CountsEachMalformationUnderItsOwnCounter) {
  std::vector<uint8_t> junk{1, 2, 3};
  sut.on_datagram(junk, 0, kT0);
  auto b = encode_packet(pkt(1));
  b[0] = 'Z';
  sut.on_datagram(b, 0, kT0);
  b = encode_packet(pkt(1));
  b[4] = 9;
  sut.on_datagram(b, 0, kT0);
  b = encode_packet(pkt(1));
  b[6] = 7;
  sut.on_datagram(b, 0, kT0);
  sut.on_datagram(encode_packet(pkt(1, {std::numeric_limits<float>::quiet_NaN(), 0, 0, 0})), 0,
                  kT0);
  sut.count_bad_source(kT0);
  const auto& c = sut.counters();
  EXPECT_EQ(c.datagrams, 6u);
  EXPECT_EQ(c.bad_size, 1u);
  EXPECT_EQ(c.bad_magic, 1u);
  EXPECT_EQ(c.bad_version, 1u);
  EXPECT_EQ(c.bad_header, 1u);
  EXPECT_EQ(c.non_finite, 1u);
  EXPECT_EQ(c.bad_source, 1u);
  EXPECT_EQ(c.dropped(), 6u);
  EXPECT_EQ(c.accepted, 0u);
  EXPECT_TRUE(sut.stale(kT0)) << "nothing valid yet";
}

TEST_F(PoseStreamTest, CountsGapsAndDropsDuplicatesAndLatePackets) {
  ASSERT_TRUE(feed(pkt(10), kT0));
  ASSERT_TRUE(feed(pkt(11), kT0 + 1 * kMs));
  ASSERT_TRUE(feed(pkt(15), kT0 + 2 * kMs));   // 12, 13, 14 missing
  EXPECT_FALSE(feed(pkt(15), kT0 + 3 * kMs));  // duplicate
  EXPECT_FALSE(feed(pkt(13), kT0 + 4 * kMs));  // late
  ASSERT_TRUE(feed(pkt(16), kT0 + 5 * kMs));
  const auto& c = sut.counters();
  EXPECT_EQ(c.seq_missing, 3u);
  EXPECT_EQ(c.seq_duplicate, 1u);
  EXPECT_EQ(c.seq_out_of_order, 1u);
  EXPECT_EQ(c.accepted, 4u);
  EXPECT_EQ(c.seq_restart, 0u);
}

TEST_F(PoseStreamTest, SequenceWrapsAroundWithoutGaps) {
  ASSERT_TRUE(feed(pkt(0xFFFFFFFEu), kT0));
  ASSERT_TRUE(feed(pkt(0xFFFFFFFFu), kT0 + kMs));
  ASSERT_TRUE(feed(pkt(0), kT0 + 2 * kMs));
  ASSERT_TRUE(feed(pkt(1), kT0 + 3 * kMs));
  EXPECT_EQ(sut.counters().seq_missing, 0u);
  EXPECT_EQ(sut.counters().seq_out_of_order, 0u);
}

TEST_F(PoseStreamTest, ASenderRestartResynchronisesInsteadOfDroppingEverything) {
  ASSERT_TRUE(feed(pkt(50'000), kT0));
  ASSERT_TRUE(feed(pkt(0), kT0 + kMs)) << "far behind: a restarted sender";
  ASSERT_TRUE(feed(pkt(1), kT0 + 2 * kMs));
  ASSERT_TRUE(feed(pkt(900'000), kT0 + 3 * kMs)) << "far ahead: also a restart, not 900k losses";
  EXPECT_EQ(sut.counters().seq_restart, 2u);
  EXPECT_EQ(sut.counters().seq_missing, 0u);
}

TEST_F(PoseStreamTest, GoesStaleAfterTheTimeoutAndRecoversOnTheNextSample) {
  ASSERT_TRUE(feed(pkt(1), kT0));
  sut.update(kT0 + 400 * kMs);
  EXPECT_FALSE(sut.stale(kT0 + 400 * kMs));
  sut.update(kT0 + 501 * kMs);
  EXPECT_TRUE(sut.stale(kT0 + 501 * kMs));
  EXPECT_EQ(sut.counters().stale_events, 1u);
  sut.update(kT0 + 800 * kMs);
  EXPECT_EQ(sut.counters().stale_events, 1u) << "one event per transition";
  // after staleness any sequence number is a fresh start (no gap, no restart)
  ASSERT_TRUE(feed(pkt(7), kT0 + 900 * kMs));
  EXPECT_FALSE(sut.stale(kT0 + 900 * kMs));
  EXPECT_EQ(sut.counters().seq_missing, 0u);
  EXPECT_EQ(sut.counters().seq_out_of_order, 0u);
}

TEST_F(PoseStreamTest, CountsAStaleEventEvenWhenOnlyDatagramsRevealIt) {
  ASSERT_TRUE(feed(pkt(1), kT0));
  ASSERT_TRUE(feed(pkt(2), kT0 + 2000 * kMs));  // no update() in between
  EXPECT_EQ(sut.counters().stale_events, 1u);
}

// ---- OpenHMD device selection and frozen detection (pure parts) ----

std::vector<OhmdDeviceInfo> openhmd_like_list() {
  return {{0, "OpenHMD", "External Device", "(none)", 0, 6},
          {1, "OpenHMD", "HMD Null Device", "(none)", 0, 5},
          {2, "OpenHMD", "Left Controller Null Device", "(none)", 1, 15},
          {3, "Oculus VR, Inc.", "Rift (CV1)", "/dev/hidraw3", 0, 6}};
}

TEST(SelectDeviceTest, AutomaticSelectionSkipsNullAndExternalDevices) {
  EXPECT_EQ(select_device(openhmd_like_list(), -1, "").value_or(99), 3u);
  auto only_sim = openhmd_like_list();
  only_sim.pop_back();
  const auto r = select_device(only_sim, -1, "");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("HMD Null Device"), std::string::npos) << "lists the devices";
}

TEST(SelectDeviceTest, ByProductSubstringCaseInsensitiveOrByIndex) {
  EXPECT_EQ(select_device(openhmd_like_list(), -1, "hmd null").value_or(99), 1u);
  EXPECT_EQ(select_device(openhmd_like_list(), -1, "rift").value_or(99), 3u);
  EXPECT_EQ(select_device(openhmd_like_list(), 2, "").value_or(99), 2u);
  EXPECT_FALSE(select_device(openhmd_like_list(), 9, "").has_value());
  EXPECT_FALSE(select_device(openhmd_like_list(), -1, "Vive").has_value());
}

TEST(FrozenDetectorTest, FrozenOnlyAfterTheValueStaysBitIdenticalPastTheTimeout) {
  FrozenDetector sut(100 * kMs);
  const std::array<float, 4> a{0, 0, 0, 1}, b{0, 1e-7f, 0, 1};
  EXPECT_FALSE(sut.observe(a, kT0));
  EXPECT_FALSE(sut.observe(a, kT0 + 100 * kMs));
  EXPECT_TRUE(sut.observe(a, kT0 + 101 * kMs));
  EXPECT_FALSE(sut.observe(b, kT0 + 102 * kMs)) << "any change unfreezes";
  FrozenDetector off(0);
  EXPECT_FALSE(off.observe(a, kT0));
  EXPECT_FALSE(off.observe(a, kT0 + 1'000'000 * kMs));
}

}  // namespace
}  // namespace mimic::headset_gateway
