#pragma once
// CDR payloads of mimic messages as stored in recordings: XCDR1 (plain CDR, every type is
// @final), little endian, with the 4-byte encapsulation header {0x00, 0x01, 0x00, 0x00}, exactly
// what a DDS writer puts on the wire. Serialisation is the IDL-generated class's own
// serialize()/deserialize() through Fast CDR, so it is the same code the DDS backends use.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "mimic/msg/introspect.hpp"

namespace mimic::record {

// The IDL text of every mimic message type (idl/*.idl, common.idl first, preprocessor lines
// removed): the data of each Schema record (encoding "omgidl"). Generated at configure time.
const std::string& idl_schema_text();

namespace detail {

// Walks a payload as T would be read (XCDR1 alignment relative to the end of the encapsulation
// header) without allocating: every string and sequence length must fit in what is left. Run
// before deserialize() so a corrupt length cannot make Fast CDR allocate gigabytes.
struct CdrCheck {
  const uint8_t* p;  // first byte after the encapsulation header
  size_t n;
  bool little;
  size_t pos = 0;
  bool ok = true;

  bool align(size_t a) {
    const size_t np = (pos + a - 1) / a * a;
    if (np > n) return ok = false;
    pos = np;
    return true;
  }
  bool take(size_t k) {
    if (k > n - pos) return ok = false;
    pos += k;
    return true;
  }
  uint32_t u32() {
    if (!align(4) || !take(4)) return 0;
    const uint8_t* q = p + pos - 4;
    return little ? (q[0] | q[1] << 8 | q[2] << 16 | static_cast<uint32_t>(q[3]) << 24)
                  : (q[3] | q[2] << 8 | q[1] << 16 | static_cast<uint32_t>(q[0]) << 24);
  }
  template <class T>
  void operator()(const char*, T& v) {
    visit(v);
  }
  template <class T>
  void visit(T& v) {
    if (!ok) return;
    using U = std::remove_cv_t<T>;
    if constexpr (std::is_same_v<U, std::string>) {
      const uint32_t len = u32();
      if (ok) take(len);
    } else if constexpr (std::is_arithmetic_v<U>) {
      if (align(sizeof(U))) take(sizeof(U));
    } else if constexpr (std::is_enum_v<U>) {
      if (align(4)) take(4);
    } else if constexpr (msg::IsVector<U>::value) {
      using E = typename U::value_type;
      const uint32_t count = u32();
      if (!ok || count == 0) return;
      if constexpr (std::is_arithmetic_v<E>) {
        if (!align(sizeof(E))) return;
        if (count > (n - pos) / sizeof(E)) {
          ok = false;
          return;
        }
        pos += count * sizeof(E);
      } else {
        if (count > n - pos) {
          ok = false;
          return;
        }
        E e{};
        for (uint32_t i = 0; i < count && ok; ++i) visit(e);
      }
    } else if constexpr (msg::IsArray<U>::value) {
      for (auto& e : v) visit(e);
    } else {
      msg::reflect(v, *this);  // qualified: ADL misses it for the ROS 2 types (::sensor_msgs::...)
    }
  }
};

}  // namespace detail

template <class T>
void serialize_cdr(const T& msg, std::vector<uint8_t>& out) {
  // zeroed, not resized: Fast CDR skips alignment padding without writing it, so a reused buffer
  // (the recorder's) would carry the previous payload's bytes in the padding
  out.assign(T::getCdrSerializedSize(msg) + 4, 0);
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(out.data()), out.size());
  eprosima::fastcdr::Cdr ser(buffer, eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  ser.serialize_encapsulation();
  msg.serialize(ser);
  out.resize(ser.getSerializedDataLength());
}

// Decodes a payload written by serialize_cdr (or any XCDR1 writer, either endianness). Returns
// false with a reason when the payload is not plain CDR or does not decode as T.
template <class T>
bool deserialize_cdr(const uint8_t* data, size_t size, T& msg, std::string& error) {
  if (size < 4) {
    error = "payload of " + std::to_string(size) +
            " bytes is shorter than the CDR encapsulation header";
    return false;
  }
  if (data[0] != 0x00 || (data[1] != 0x00 && data[1] != 0x01)) {
    error = "encapsulation " + std::to_string(data[0]) + "," + std::to_string(data[1]) +
            " is not plain CDR (XCDR1)";
    return false;
  }
  {
    detail::CdrCheck check{data + 4, size - 4, data[1] == 0x01};
    T probe;
    check.visit(probe);
    if (!check.ok) {
      error = "CDR payload of " + std::to_string(size) +
              " bytes does not decode: a field or length runs past byte " +
              std::to_string(check.pos + 4);
      return false;
    }
  }
  try {
    eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(const_cast<uint8_t*>(data)), size);
    eprosima::fastcdr::Cdr des(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                               eprosima::fastcdr::Cdr::DDS_CDR);
    des.read_encapsulation();
    msg = T();
    msg.deserialize(des);
  } catch (const eprosima::fastcdr::exception::Exception& e) {
    error = std::string("CDR decode failed: ") + e.what();
    return false;
  } catch (const std::exception& e) {  // e.g. bad_alloc from a corrupt sequence length
    error = std::string("CDR decode failed: ") + e.what();
    return false;
  }
  return true;
}

}  // namespace mimic::record
