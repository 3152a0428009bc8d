#pragma once
// The Xsens MVN real-time network streaming protocol (UDP, big-endian), as a pure parser: bytes in,
// validated values or a drop reason out. Nothing here trusts the sender: every size, count, id and
// float is checked before it is used. No DDS, no sockets.
//
// Datagram = 24-byte header + payload (docs/operator_input.md, DESIGN.md "Devices and protocols"):
//   0  6  "MXTP" + two ASCII hex digits of the message type ("MXTP02")
//   6  4  sample counter (u32)
//  10  1  datagram counter: bits 0-6 index of this datagram in the sample, bit 7 = last one
//  11  1  number of items in this datagram
//  12  4  time code (u32, ms since the start of the recording)
//  16  1  character (avatar) id
//  17  1  number of body segments (23; 0 from senders older than MVN 2019)
//  18  1  number of props (0-4)
//  19  1  number of finger segments (0 or 40)
//  20  2  reserved
//  22  2  payload size (u16) = datagram size - 24
#include <tl/expected.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace mimic::mvn_gateway {

constexpr size_t kHeaderSize = 24;
constexpr uint16_t kDefaultPort = 9763;
constexpr uint8_t kBodySegments = 23;       // MVN body: ids 1..23
constexpr uint8_t kMaxProps = 4;            // ids 24..27 when present
constexpr uint8_t kFingerSegments = 40;     // 20 per hand, both hands or none
constexpr uint8_t kLastDatagramBit = 0x80;  // datagram counter MSB
constexpr uint8_t kMaxDatagramIndex = 0x7F;

// Message types: the two hex digits after "MXTP".
enum class MessageType : uint8_t {
  euler_pose = 0x01,       // per segment: id, position, Euler rotation (deg); Y up
  quaternion_pose = 0x02,  // per segment: id, position, quaternion w,x,y,z; Z up
  points = 0x03,           // per point: id, position; Y up
  meta_data = 0x12,        // "key:value\n" lines (name, xmid, color, ...)
  scaling = 0x13,          // null-pose segment origins and points
  joint_angles = 0x20,     // per joint: parent point id, child point id, 3 angles (deg)
  center_of_mass = 0x24,   // position (and, from newer senders, velocity + acceleration)
  time_code = 0x25,        // "HH:MM:SS.mmm"
};
// True for the message types this parser decodes (the list above).
bool is_supported(uint8_t type);
const char* type_name(uint8_t type);  // "quaternion_pose", ..., "unknown"
// Fixed size of one item in bytes for the itemised types (01, 02, 03, 20), else 0.
size_t item_size(uint8_t type);

// Why a datagram (or a reassembled sample) was dropped. Every value is a health counter
// ("dropped_<name>").
enum class DropReason : uint8_t {
  too_short,             // fewer than 24 bytes
  bad_magic,             // not "MXTP" + two hex digits
  size_mismatch,         // datagram size != 24 + payload size
  item_count_mismatch,   // payload size != items x item size, or a sample's items != its segments
  bad_header_counts,     // body segments not 23 (or 0), props > 4, fingers not 0 or 40
  bad_character,         // character id above the configured limit
  bad_segment_id,        // segment id out of range for the header's counts, or repeated
  non_finite,            // NaN or infinity
  out_of_range,          // absurd position / angle, or a quaternion that is not unit
  bad_payload,           // structure of meta data / scaling / time code / centre of mass invalid
  bad_datagram_counter,  // index beyond 127 parts, or parts disagree on which one is last
  duplicate_datagram,    // the same part of a sample twice, or a part of a finished sample
  inconsistent_parts,    // parts of one sample disagree on time code or counts
  incomplete,            // a split sample whose parts did not all arrive in time
  too_many_pending,      // reassembly table full: the oldest unfinished sample is evicted
};
constexpr size_t kDropReasonCount = 15;
const char* to_string(DropReason r);

struct Header {
  uint8_t type = 0;
  uint32_t sample_counter = 0;
  uint8_t datagram_counter = 0;
  uint8_t item_count = 0;
  uint32_t time_code_ms = 0;
  uint8_t character_id = 0;
  uint8_t body_segment_count = 0;
  uint8_t prop_count = 0;
  uint8_t finger_segment_count = 0;
  uint16_t reserved = 0;
  uint16_t payload_size = 0;

  uint8_t index() const { return static_cast<uint8_t>(datagram_counter & kMaxDatagramIndex); }
  bool last() const { return (datagram_counter & kLastDatagramBit) != 0; }
  // Senders older than MVN 2019 leave the three count bytes 0; their body has 23 segments.
  uint8_t body_segments() const {
    return body_segment_count == 0 ? kBodySegments : body_segment_count;
  }
  // Items a full pose sample carries (body, then props, then left and right fingers).
  size_t pose_items() const {
    return static_cast<size_t>(body_segments()) + prop_count + finger_segment_count;
  }
};

struct SegmentQuat {  // type 02 item
  int32_t id = 0;
  std::array<float, 3> position{};     // stream units (metres in practice; the spec says cm)
  std::array<float, 4> orientation{};  // w, x, y, z
};
struct SegmentEuler {  // type 01 item
  int32_t id = 0;
  std::array<float, 3> position{};
  std::array<float, 3> rotation_deg{};
};
struct Point {  // type 03 item
  int32_t id = 0;
  std::array<float, 3> position{};
};
struct JointAngle {             // type 20 item
  int32_t parent_point_id = 0;  // 256 * segment id + local point id
  int32_t child_point_id = 0;
  std::array<float, 3> rotation_deg{};
};
struct CenterOfMass {  // type 24
  std::array<float, 3> position{};
  bool has_derivatives = false;  // 36-byte form: velocity and acceleration follow
  std::array<float, 3> velocity{};
  std::array<float, 3> acceleration{};
};
struct MetaData {                                            // type 12
  std::vector<std::pair<std::string, std::string>> entries;  // in datagram order
  const std::string* find(const std::string& key) const;
};
struct Scaling {  // type 13
  struct Segment {
    std::string name;
    std::array<float, 3> origin{};
  };
  struct ScalePoint {
    uint16_t segment_id = 0;
    uint16_t point_id = 0;
    std::string name;
    uint32_t flags = 0;
    std::array<float, 3> position{};
  };
  std::vector<Segment> segments;
  std::vector<ScalePoint> points;
};
struct TimeCode {    // type 25
  std::string text;  // "HH:MM:SS.mmm"
  uint32_t ms_of_day = 0;
};

// One decoded payload. Only the member matching header.type is filled.
struct Payload {
  std::vector<SegmentQuat> quaternion;
  std::vector<SegmentEuler> euler;
  std::vector<Point> points;
  std::vector<JointAngle> joint_angles;
  CenterOfMass center_of_mass;
  MetaData meta_data;
  Scaling scaling;
  TimeCode time_code;
  void clear();
};

// Limits a parse checks against (the gateway's configuration).
struct Limits {
  int max_character_id = 15;         // character ids 0..max are accepted
  double max_abs_position = 1.0e4;   // stream units
  double max_abs_angle_deg = 1.0e4;  // Euler / joint angles
  double quaternion_norm_tolerance = 1.0e-2;
};

template <class T>
using Parsed = tl::expected<T, DropReason>;

// Decodes and validates the 24-byte header, including counts and the character id against
// limits, and checks that `size` (the datagram's byte count) equals 24 + payload size.
Parsed<Header> parse_header(const uint8_t* data, size_t size, const Limits& limits = {});

// Decodes the payload of a supported message type. For itemised types `items` is the number of
// items in `payload` (the header's item count, or the sum over the parts of a split sample).
// `out` is cleared first; its vectors are reused (no allocation once warmed up).
tl::expected<void, DropReason> parse_payload(const Header& h, size_t items, const uint8_t* payload,
                                             size_t size, const Limits& limits, Payload& out);

// A whole datagram: header + payload. Unsupported (unknown) types yield the header only; the
// caller skips them by payload size.
struct Datagram {
  Header header;
  Payload payload;
};
tl::expected<void, DropReason> parse_datagram(const uint8_t* data, size_t size,
                                              const Limits& limits, Datagram& out);

// Big-endian readers and writers (shared with the encoder).
namespace be {
inline uint16_t u16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }
inline uint32_t u32(const uint8_t* p) {
  return (static_cast<uint32_t>(p[0]) << 24) | (static_cast<uint32_t>(p[1]) << 16) |
         (static_cast<uint32_t>(p[2]) << 8) | static_cast<uint32_t>(p[3]);
}
inline int32_t i32(const uint8_t* p) { return static_cast<int32_t>(u32(p)); }
float f32(const uint8_t* p);
void put_u16(uint8_t* p, uint16_t v);
void put_u32(uint8_t* p, uint32_t v);
void put_f32(uint8_t* p, float v);
}  // namespace be

}  // namespace mimic::mvn_gateway
