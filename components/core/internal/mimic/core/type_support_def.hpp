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
  // Bytes as received, including the encapsulation header. False on malformed input.
  bool (*deserialize)(const uint8_t* data, size_t size, void* sample);
};

}  // namespace mimic::dds
