#pragma once
// JSON of strings and of a message's field tree (through the generated reflect()), exact enough to
// compare values with other implementations (tests/ros2 and tests/record check Foxglove's decoded
// messages against it):
//   structs    objects, fields in IDL order
//   sequences  arrays (uint8 too, as numbers)
//   strings    JSON strings (control characters escaped)
//   integers   numbers up to 32 bits; 64-bit integers as decimal strings (a JSON number is not
//              exact beyond 2^53)
//   floats     17 significant digits (every IEEE double reads back exactly; JavaScript's Number
//              too); non-finite values as null
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <type_traits>

#include "mimic/msg/introspect.hpp"

namespace mimic::record {

inline std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      o += '\\';
      o += ch;
    } else if (u < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(u));
      o += b;
    } else {
      o += ch;
    }
  }
  return o + "\"";
}

namespace detail {

struct ToJson {
  std::string& out;

  template <class T>
  void operator()(const char* name, T& value) const {
    if (out.back() != '{') out += ", ";
    out += json_string(name) + ": ";
    visit(value);
  }
  template <class T>
  void visit(T& value) const {
    using U = std::remove_cv_t<T>;
    if constexpr (std::is_same_v<U, std::string>) {
      out += json_string(value);
    } else if constexpr (std::is_same_v<U, bool>) {
      out += value ? "true" : "false";
    } else if constexpr (std::is_floating_point_v<U>) {
      char b[40];
      std::snprintf(b, sizeof b, "%.17g", static_cast<double>(value));
      out += std::isfinite(value) ? b : "null";
    } else if constexpr (std::is_integral_v<U> && sizeof(U) == 8) {
      out += "\"" + std::to_string(value) + "\"";
    } else if constexpr (std::is_integral_v<U> || std::is_enum_v<U>) {
      out += std::to_string(static_cast<int64_t>(value));
    } else if constexpr (msg::IsVector<U>::value || msg::IsArray<U>::value) {
      out += "[";
      bool first = true;
      for (auto& e : value) {
        if (!first) out += ", ";
        first = false;
        visit(e);
      }
      out += "]";
    } else {
      out += "{";
      msg::reflect(value, *this);  // qualified: ADL misses it for the ROS 2 types
      out += "}";
    }
  }
};

}  // namespace detail

// The field tree of msg as one line of JSON (see the top of the file).
template <class T>
std::string to_json(const T& msg) {
  std::string out;
  detail::ToJson{out}.visit(const_cast<T&>(msg));
  return out;
}

}  // namespace mimic::record
