#pragma once
// The definition of TypeSupport: how a backend creates, serialises and deserialises a message
// type. Included only by the backends and the generated type_support.cpp (never by components).
#include <cstdint>
#include <cstring>
#include <vector>

#include "mimic/core/type_support.hpp"

namespace eprosima::fastdds::dds {
class TopicDataType;
}

namespace mimic::dds {

struct TypeSupport {
  const char* name;  // registered type name, identical on both vendors: "mimic::msg::X"
  eprosima::fastdds::dds::TopicDataType* (*make_fast_type)();
  // CDR (XCDR1, little endian) including the 4-byte encapsulation header.
  bool (*serialize)(const void* sample, std::vector<uint8_t>& out);
  // Bytes as received, including the encapsulation header. False on malformed input. The Cyclone
  // backend's decoder.
  bool (*deserialize)(const uint8_t* data, size_t size, void* sample);
  // Test hook (tests/unit, tests/fuzz), not used by the facade: the Fast DDS backend's decoder,
  // i.e. the deserialize() of the type make_fast_type() registers, run on a SerializedPayload_t
  // holding a copy of exactly `size` bytes.
  bool (*fast_deserialize)(const uint8_t* data, size_t size, void* sample);
};

// Fast DDS deserialises a sample inside DataReader::take, on the taking thread, and hides a
// failure from its caller. The registered type records failures here so the Fast DDS reader can
// count them and never hand out the sample of a failed deserialisation.
struct FastDecodeFailures {
  uint64_t count = 0;
  const void* last_sample = nullptr;  // target of the last deserialisation, if it failed
};
inline FastDecodeFailures& fast_decode_failures() {
  thread_local FastDecodeFailures f;
  return f;
}

}  // namespace mimic::dds
