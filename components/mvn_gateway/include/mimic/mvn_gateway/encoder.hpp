#pragma once
// The sending side of the MVN protocol: a quaternion pose sample (type 02) as one datagram, or
// split over several when it does not fit `max_datagram_bytes` (as MVN does when the MTU is
// small). Used by mimic_replay, the benchmarks and the fuzz seed corpus. The unit tests do not use
// it: they build their datagrams with their own encoder, straight from the spec.
#include <cstdint>
#include <vector>

#include "mimic/mvn_gateway/protocol.hpp"

namespace mimic::mvn_gateway {

struct SampleHeader {
  uint32_t sample_counter = 0;
  uint32_t time_code_ms = 0;
  uint8_t character_id = 0;
  uint8_t body_segment_count = kBodySegments;
  uint8_t prop_count = 0;
  uint8_t finger_segment_count = 0;
};

// Smallest max_datagram_bytes that carries one quaternion item per datagram.
constexpr size_t kMinDatagramBytes = kHeaderSize + 32;

// Writes the 24-byte header for a datagram of `type` at out[0..24).
void encode_header(uint8_t type, const SampleHeader& h, uint8_t datagram_counter,
                   uint8_t item_count, uint16_t payload_size, uint8_t* out);

// Encodes `items` (in data order: body, props, left fingers, right fingers) into datagrams of at
// most max_datagram_bytes (clamped to kMinDatagramBytes..65507). `out` is resized to the number
// of datagrams; its buffers are reused. Returns false if more than 128 datagrams would be needed.
bool encode_quaternion_pose(const SampleHeader& h, const std::vector<SegmentQuat>& items,
                            size_t max_datagram_bytes, std::vector<std::vector<uint8_t>>& out);

}  // namespace mimic::mvn_gateway
