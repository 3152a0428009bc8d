#pragma once
// make_type_support<T, PubSubType>(): used only by the generated type_support.cpp.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include <new>
#include <stdexcept>
#include <string>

#include "mimic/core/type_support_def.hpp"

namespace mimic::dds {

template <class T>
bool serialize_cdr(const void* sample, std::vector<uint8_t>& out) {
  const T& msg = *static_cast<const T*>(sample);
  const size_t size = 4 + T::getCdrSerializedSize(msg);
  out.resize(size);
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(out.data()), size);
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  try {
    cdr.serialize_encapsulation();
    msg.serialize(cdr);
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return false;
  }
  out.resize(cdr.getSerializedDataLength());
  return true;
}

template <class T>
bool deserialize_cdr(const uint8_t* data, size_t size, void* sample) {
  if (size < 4) return false;
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(const_cast<uint8_t*>(data)), size);
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  try {
    cdr.read_encapsulation();
    static_cast<T*>(sample)->deserialize(cdr);
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return false;
  } catch (const std::bad_alloc&) {  // a corrupt length field asking for gigabytes
    return false;
  } catch (const std::length_error&) {
    return false;
  }
  return true;
}

// The type the Fast DDS backend registers. fastddsgen's deserialize() catches only
// NotEnoughMemoryException: a boolean byte other than 0/1 or an unknown encapsulation kind
// (BadParamException) escaped from DataReader::take into the node. Here every decoding error is
// `false`, and recorded in fast_decode_failures().
template <class PubSubType>
class CheckedPubSubType final : public PubSubType {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    bool ok = false;
    try {
      ok = PubSubType::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
    } catch (const std::bad_alloc&) {
    } catch (const std::length_error&) {
    }
    FastDecodeFailures& failed = fast_decode_failures();
    if (!ok) {
      ++failed.count;
      failed.last_sample = data;
    } else if (failed.last_sample == data) {
      failed.last_sample = nullptr;
    }
    return ok;
  }
};

template <class PubSubType>
bool deserialize_fast(const uint8_t* data, size_t size, void* sample) {
  static CheckedPubSubType<PubSubType> type;  // deserialize() uses no member state
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<uint32_t>(size);
  return type.deserialize(&payload, sample);
}

template <class T, class PubSubType>
TypeSupport make_type_support() {
  TypeSupport ts{};
  PubSubType probe;
  static std::string name = probe.getName();
  ts.name = name.c_str();
  ts.make_fast_type = []() -> eprosima::fastdds::dds::TopicDataType* {
    return new CheckedPubSubType<PubSubType>();
  };
  ts.serialize = &serialize_cdr<T>;
  ts.deserialize = &deserialize_cdr<T>;
  ts.fast_deserialize = &deserialize_fast<PubSubType>;
  return ts;
}

}  // namespace mimic::dds
