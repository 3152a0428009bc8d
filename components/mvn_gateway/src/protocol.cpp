#include "mimic/mvn_gateway/protocol.hpp"

#include <bitset>
#include <cmath>
#include <cstring>
#include <string_view>

namespace mimic::mvn_gateway {

namespace be {
float f32(const uint8_t* p) {
  const uint32_t u = u32(p);
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}
void put_u16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v >> 8);
  p[1] = static_cast<uint8_t>(v);
}
void put_u32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v >> 24);
  p[1] = static_cast<uint8_t>(v >> 16);
  p[2] = static_cast<uint8_t>(v >> 8);
  p[3] = static_cast<uint8_t>(v);
}
void put_f32(uint8_t* p, float v) {
  uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  put_u32(p, u);
}
}  // namespace be

bool is_supported(uint8_t type) {
  switch (static_cast<MessageType>(type)) {
    case MessageType::euler_pose:
    case MessageType::quaternion_pose:
    case MessageType::points:
    case MessageType::meta_data:
    case MessageType::scaling:
    case MessageType::joint_angles:
    case MessageType::center_of_mass:
    case MessageType::time_code: return true;
  }
  return false;
}

const char* type_name(uint8_t type) {
  switch (static_cast<MessageType>(type)) {
    case MessageType::euler_pose: return "euler_pose";
    case MessageType::quaternion_pose: return "quaternion_pose";
    case MessageType::points: return "points";
    case MessageType::meta_data: return "meta_data";
    case MessageType::scaling: return "scaling";
    case MessageType::joint_angles: return "joint_angles";
    case MessageType::center_of_mass: return "center_of_mass";
    case MessageType::time_code: return "time_code";
  }
  return "unknown";
}

size_t item_size(uint8_t type) {
  switch (static_cast<MessageType>(type)) {
    case MessageType::euler_pose: return 28;
    case MessageType::quaternion_pose: return 32;
    case MessageType::points: return 16;
    case MessageType::joint_angles: return 20;
    default: return 0;
  }
}

const char* to_string(DropReason r) {
  switch (r) {
    case DropReason::too_short: return "too_short";
    case DropReason::bad_magic: return "bad_magic";
    case DropReason::size_mismatch: return "size_mismatch";
    case DropReason::item_count_mismatch: return "item_count_mismatch";
    case DropReason::bad_header_counts: return "bad_header_counts";
    case DropReason::bad_character: return "bad_character";
    case DropReason::bad_segment_id: return "bad_segment_id";
    case DropReason::non_finite: return "non_finite";
    case DropReason::out_of_range: return "out_of_range";
    case DropReason::bad_payload: return "bad_payload";
    case DropReason::bad_datagram_counter: return "bad_datagram_counter";
    case DropReason::duplicate_datagram: return "duplicate_datagram";
    case DropReason::inconsistent_parts: return "inconsistent_parts";
    case DropReason::incomplete: return "incomplete";
    case DropReason::too_many_pending: return "too_many_pending";
  }
  return "unknown";
}

const std::string* MetaData::find(const std::string& key) const {
  for (const auto& [k, v] : entries) {
    if (k == key) return &v;
  }
  return nullptr;
}

void Payload::clear() {
  quaternion.clear();
  euler.clear();
  points.clear();
  joint_angles.clear();
  center_of_mass = {};
  meta_data.entries.clear();
  scaling.segments.clear();
  scaling.points.clear();
  time_code = {};
}

namespace {

using Result = tl::expected<void, DropReason>;
tl::unexpected<DropReason> drop(DropReason r) { return tl::unexpected<DropReason>(r); }

int hex_digit(uint8_t c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// Reads n floats at p, checks they are finite and |v| <= limit.
template <size_t N>
Result floats(const uint8_t* p, double limit, std::array<float, N>& out) {
  for (size_t i = 0; i < N; ++i) {
    out[i] = be::f32(p + 4 * i);
    if (!std::isfinite(out[i])) return drop(DropReason::non_finite);
  }
  for (size_t i = 0; i < N; ++i) {
    if (std::fabs(static_cast<double>(out[i])) > limit) return drop(DropReason::out_of_range);
  }
  return {};
}

// Segment ids of a pose datagram: 1..pose_items, each at most once per datagram.
class SegmentIds {
 public:
  explicit SegmentIds(const Header& h) : max_(h.pose_items()) {}
  Result take(int32_t id) {
    if (id < 1 || static_cast<size_t>(id) > max_) return drop(DropReason::bad_segment_id);
    if (seen_.test(static_cast<size_t>(id))) return drop(DropReason::bad_segment_id);
    seen_.set(static_cast<size_t>(id));
    return {};
  }

 private:
  size_t max_;
  std::bitset<256> seen_;
};

Result point_id(int32_t id, const Header& h) {
  // 256 * segment id + local point id, on a segment the character has
  if (id < 256) return drop(DropReason::bad_segment_id);
  const auto segment = static_cast<size_t>(id >> 8);
  if (segment > h.pose_items()) return drop(DropReason::bad_segment_id);
  return {};
}

Result itemised(const Header& h, size_t items, const uint8_t* p, size_t size, const Limits& lim,
                Payload& out) {
  const size_t isz = item_size(h.type);
  if (items == 0 || size != items * isz) return drop(DropReason::item_count_mismatch);
  const auto type = static_cast<MessageType>(h.type);
  if ((type == MessageType::quaternion_pose || type == MessageType::euler_pose) &&
      items > h.pose_items()) {
    return drop(DropReason::item_count_mismatch);
  }
  SegmentIds ids(h);
  for (size_t i = 0; i < items; ++i, p += isz) {
    switch (type) {
      case MessageType::quaternion_pose: {
        SegmentQuat s;
        s.id = be::i32(p);
        if (auto r = ids.take(s.id); !r) return r;
        if (auto r = floats(p + 4, lim.max_abs_position, s.position); !r) return r;
        if (auto r = floats(p + 16, 1.0 + lim.quaternion_norm_tolerance, s.orientation); !r)
          return r;
        double n2 = 0;
        for (float c : s.orientation) n2 += static_cast<double>(c) * static_cast<double>(c);
        if (std::fabs(std::sqrt(n2) - 1.0) > lim.quaternion_norm_tolerance)
          return drop(DropReason::out_of_range);
        out.quaternion.push_back(s);
        break;
      }
      case MessageType::euler_pose: {
        SegmentEuler s;
        s.id = be::i32(p);
        if (auto r = ids.take(s.id); !r) return r;
        if (auto r = floats(p + 4, lim.max_abs_position, s.position); !r) return r;
        if (auto r = floats(p + 16, lim.max_abs_angle_deg, s.rotation_deg); !r) return r;
        out.euler.push_back(s);
        break;
      }
      case MessageType::points: {
        Point s;
        s.id = be::i32(p);
        if (s.id < 0) return drop(DropReason::bad_segment_id);
        if (auto r = floats(p + 4, lim.max_abs_position, s.position); !r) return r;
        out.points.push_back(s);
        break;
      }
      case MessageType::joint_angles: {
        JointAngle j;
        j.parent_point_id = be::i32(p);
        j.child_point_id = be::i32(p + 4);
        if (auto r = point_id(j.parent_point_id, h); !r) return r;
        if (auto r = point_id(j.child_point_id, h); !r) return r;
        if (auto r = floats(p + 8, lim.max_abs_angle_deg, j.rotation_deg); !r) return r;
        out.joint_angles.push_back(j);
        break;
      }
      default: return drop(DropReason::bad_payload);
    }
  }
  return {};
}

// Byte cursor over an untrusted payload: every read is bounds-checked.
class Cursor {
 public:
  Cursor(const uint8_t* p, size_t n) : p_(p), n_(n) {}
  size_t left() const { return n_ - pos_; }
  bool u16(uint16_t& v) {
    if (left() < 2) return false;
    v = be::u16(p_ + pos_);
    pos_ += 2;
    return true;
  }
  bool u32(uint32_t& v) {
    if (left() < 4) return false;
    v = be::u32(p_ + pos_);
    pos_ += 4;
    return true;
  }
  bool i32(int32_t& v) {
    uint32_t u = 0;
    if (!u32(u)) return false;
    v = static_cast<int32_t>(u);
    return true;
  }
  // A protocol string: int32 byte length, then UTF-8 bytes, not terminated.
  bool str(std::string& s, size_t max_len) {
    int32_t len = 0;
    if (!i32(len) || len < 0 || static_cast<size_t>(len) > max_len ||
        static_cast<size_t>(len) > left())
      return false;
    s.assign(reinterpret_cast<const char*>(p_ + pos_), static_cast<size_t>(len));
    pos_ += static_cast<size_t>(len);
    return s.find('\0') == std::string::npos;
  }
  Result vec3(double limit, std::array<float, 3>& out) {
    if (left() < 12) return drop(DropReason::bad_payload);
    auto r = floats(p_ + pos_, limit, out);
    pos_ += 12;
    return r;
  }

 private:
  const uint8_t* p_;
  size_t n_;
  size_t pos_ = 0;
};

constexpr size_t kMaxName = 256;
constexpr uint32_t kMaxScaleSegments = 256;
constexpr uint32_t kMaxScalePoints = 4096;

Result scaling(const uint8_t* p, size_t size, const Limits& lim, Scaling& out) {
  Cursor c(p, size);
  uint32_t n = 0;
  if (!c.u32(n) || n > kMaxScaleSegments) return drop(DropReason::bad_payload);
  for (uint32_t i = 0; i < n; ++i) {
    Scaling::Segment s;
    if (!c.str(s.name, kMaxName)) return drop(DropReason::bad_payload);
    if (auto r = c.vec3(lim.max_abs_position, s.origin); !r) return r;
    out.segments.push_back(std::move(s));
  }
  if (!c.u32(n) || n > kMaxScalePoints) return drop(DropReason::bad_payload);
  for (uint32_t i = 0; i < n; ++i) {
    Scaling::ScalePoint s;
    if (!c.u16(s.segment_id) || !c.u16(s.point_id) || !c.str(s.name, kMaxName) || !c.u32(s.flags)) {
      return drop(DropReason::bad_payload);
    }
    if (auto r = c.vec3(lim.max_abs_position, s.position); !r) return r;
    out.points.push_back(std::move(s));
  }
  if (c.left() != 0) return drop(DropReason::bad_payload);
  return {};
}

// "key:value" lines; a 4-byte big-endian length prefix (the protocol's string form) is accepted.
Result meta_data(const uint8_t* p, size_t size, MetaData& out) {
  if (size >= 4 && be::u32(p) == size - 4) {
    p += 4;
    size -= 4;
  }
  const std::string_view text(reinterpret_cast<const char*>(p), size);
  if (text.find('\0') != std::string_view::npos) return drop(DropReason::bad_payload);
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) continue;
    const size_t colon = line.find(':');
    if (colon == 0 || colon == std::string_view::npos) return drop(DropReason::bad_payload);
    out.entries.emplace_back(std::string(line.substr(0, colon)),
                             std::string(line.substr(colon + 1)));
  }
  return {};
}

// "HH:MM:SS.mmm": 12 bytes, or the protocol's string form (int32 length 12 + 12 bytes).
Result time_code(const uint8_t* p, size_t size, TimeCode& out) {
  if (size == 16 && be::u32(p) == 12) {
    p += 4;
    size -= 4;
  }
  if (size != 12) return drop(DropReason::bad_payload);
  static constexpr char kPattern[] = "dd:dd:dd.ddd";
  uint32_t v[4] = {0, 0, 0, 0};
  int field = 0;
  for (size_t i = 0; i < 12; ++i) {
    const char c = static_cast<char>(p[i]);
    if (kPattern[i] == 'd') {
      if (c < '0' || c > '9') return drop(DropReason::bad_payload);
      v[field] = v[field] * 10 + static_cast<uint32_t>(c - '0');
    } else {
      if (c != kPattern[i]) return drop(DropReason::bad_payload);
      ++field;
    }
  }
  if (v[1] > 59 || v[2] > 59) return drop(DropReason::bad_payload);
  out.text.assign(reinterpret_cast<const char*>(p), 12);
  out.ms_of_day = ((v[0] * 60 + v[1]) * 60 + v[2]) * 1000 + v[3];
  return {};
}

Result center_of_mass(const uint8_t* p, size_t size, const Limits& lim, CenterOfMass& out) {
  if (size != 12 && size != 36) return drop(DropReason::bad_payload);
  if (auto r = floats(p, lim.max_abs_position, out.position); !r) return r;
  out.has_derivatives = size == 36;
  if (out.has_derivatives) {
    // velocity and acceleration have no natural bound tighter than "finite and not absurd"
    if (auto r = floats(p + 12, lim.max_abs_position, out.velocity); !r) return r;
    if (auto r = floats(p + 24, lim.max_abs_position, out.acceleration); !r) return r;
  }
  return {};
}

}  // namespace

Parsed<Header> parse_header(const uint8_t* d, size_t size, const Limits& limits) {
  if (size < kHeaderSize || d == nullptr) return drop(DropReason::too_short);
  if (std::memcmp(d, "MXTP", 4) != 0) return drop(DropReason::bad_magic);
  const int hi = hex_digit(d[4]), lo = hex_digit(d[5]);
  if (hi < 0 || lo < 0) return drop(DropReason::bad_magic);
  Header h;
  h.type = static_cast<uint8_t>(hi * 16 + lo);
  h.sample_counter = be::u32(d + 6);
  h.datagram_counter = d[10];
  h.item_count = d[11];
  h.time_code_ms = be::u32(d + 12);
  h.character_id = d[16];
  h.body_segment_count = d[17];
  h.prop_count = d[18];
  h.finger_segment_count = d[19];
  h.reserved = be::u16(d + 20);
  h.payload_size = be::u16(d + 22);
  if (size != kHeaderSize + h.payload_size) return drop(DropReason::size_mismatch);
  const bool legacy = h.body_segment_count == 0;
  if ((h.body_segment_count != kBodySegments && !legacy) || h.prop_count > kMaxProps ||
      (h.finger_segment_count != 0 && h.finger_segment_count != kFingerSegments) ||
      (legacy && (h.prop_count != 0 || h.finger_segment_count != 0))) {
    return drop(DropReason::bad_header_counts);
  }
  if (static_cast<int>(h.character_id) > limits.max_character_id)
    return drop(DropReason::bad_character);
  return h;
}

tl::expected<void, DropReason> parse_payload(const Header& h, size_t items, const uint8_t* p,
                                             size_t size, const Limits& limits, Payload& out) {
  out.clear();
  switch (static_cast<MessageType>(h.type)) {
    case MessageType::euler_pose:
    case MessageType::quaternion_pose:
    case MessageType::points:
    case MessageType::joint_angles: return itemised(h, items, p, size, limits, out);
    case MessageType::meta_data: return meta_data(p, size, out.meta_data);
    case MessageType::scaling: return scaling(p, size, limits, out.scaling);
    case MessageType::center_of_mass: return center_of_mass(p, size, limits, out.center_of_mass);
    case MessageType::time_code: return time_code(p, size, out.time_code);
  }
  return drop(DropReason::bad_payload);
}

tl::expected<void, DropReason> parse_datagram(const uint8_t* data, size_t size,
                                              const Limits& limits, Datagram& out) {
  auto h = parse_header(data, size, limits);
  if (!h) return drop(h.error());
  out.header = *h;
  if (!is_supported(h->type)) {
    out.payload.clear();
    return {};
  }
  return parse_payload(*h, h->item_count, data + kHeaderSize, h->payload_size, limits, out.payload);
}

}  // namespace mimic::mvn_gateway
