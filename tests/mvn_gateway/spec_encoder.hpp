#pragma once
// An MVN datagram builder written from the protocol specification, field by field, independently
// of the gateway's own encoder (components/mvn_gateway/src/encoder.cpp), so that the parser is
// tested against the spec and not against itself. Every field can be set to a wrong value.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace mimic::mvn_test {

using Bytes = std::vector<uint8_t>;

inline void be32(Bytes& b, uint32_t v) {
  b.push_back(static_cast<uint8_t>(v >> 24));
  b.push_back(static_cast<uint8_t>(v >> 16));
  b.push_back(static_cast<uint8_t>(v >> 8));
  b.push_back(static_cast<uint8_t>(v));
}
inline void be16(Bytes& b, uint16_t v) {
  b.push_back(static_cast<uint8_t>(v >> 8));
  b.push_back(static_cast<uint8_t>(v));
}
inline void bef(Bytes& b, float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  be32(b, u);
}
// A protocol string: int32 length, UTF-8 bytes, no terminator.
inline void bestr(Bytes& b, const std::string& s) {
  be32(b, static_cast<uint32_t>(s.size()));
  b.insert(b.end(), s.begin(), s.end());
}

struct SpecDatagram {
  std::string id = "MXTP02";  // 6 ASCII bytes
  uint32_t sample_counter = 0;
  uint8_t datagram_counter = 0x80;
  int item_count = -1;    // -1: computed from the payload and item_size
  size_t item_size = 32;  // for the automatic item count
  uint32_t time_code = 0;
  uint8_t character = 0;
  uint8_t body = 23;
  uint8_t props = 0;
  uint8_t fingers = 0;
  uint16_t reserved = 0;
  int payload_size = -1;  // -1: the real payload size
  Bytes payload;

  Bytes bytes() const {
    Bytes b(id.begin(), id.end());
    b.resize(6, 0);
    be32(b, sample_counter);
    b.push_back(datagram_counter);
    b.push_back(static_cast<uint8_t>(
        item_count >= 0 ? item_count : (item_size ? payload.size() / item_size : 0)));
    be32(b, time_code);
    b.push_back(character);
    b.push_back(body);
    b.push_back(props);
    b.push_back(fingers);
    be16(b, reserved);
    be16(b, static_cast<uint16_t>(payload_size >= 0 ? payload_size
                                                    : static_cast<int>(payload.size())));
    b.insert(b.end(), payload.begin(), payload.end());
    return b;
  }
};

// Deterministic, distinct values for segment `id` of sample `k` (character c).
struct SegValues {
  float pos[3];
  float quat[4];  // unit, w first
};
inline SegValues seg_values(int id, uint32_t k, int c = 0) {
  k %= 1000;  // keeps values in range for any sample counter
  SegValues v{};
  v.pos[0] = 0.01f * static_cast<float>(id) + static_cast<float>(c);
  v.pos[1] = -0.02f * static_cast<float>(id) + 0.001f * static_cast<float>(k);
  v.pos[2] = 1.0f + 0.03f * static_cast<float>(id);
  const double a = 0.1 * id + 0.01 * k + 0.5 * c;  // rotation a about a tilted axis
  const double ax[3] = {0.6, 0.0, 0.8};
  v.quat[0] = static_cast<float>(std::cos(a / 2));
  for (int i = 0; i < 3; ++i) v.quat[i + 1] = static_cast<float>(std::sin(a / 2) * ax[i]);
  return v;
}

// Type 02 items for ids [first, last].
inline Bytes quat_items(int first, int last, uint32_t k = 0, int c = 0) {
  Bytes b;
  for (int id = first; id <= last; ++id) {
    const SegValues v = seg_values(id, k, c);
    be32(b, static_cast<uint32_t>(id));
    for (float x : v.pos) bef(b, x);
    for (float x : v.quat) bef(b, x);
  }
  return b;
}

// A complete single-datagram quaternion pose: 23 body segments (+ props, fingers).
inline SpecDatagram quat_pose(uint32_t k, uint8_t character = 0, uint8_t props = 0,
                              uint8_t fingers = 0) {
  SpecDatagram d;
  d.sample_counter = k;
  d.time_code = 1000 + k * 8;
  d.character = character;
  d.props = props;
  d.fingers = fingers;
  d.payload = quat_items(1, 23 + props + fingers, k, character);
  return d;
}

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

}  // namespace mimic::mvn_test
