// mimic's CDR of every ROS 2 message type (msg::Ros2Messages), as JSON lines for
// foxglove/check.mjs (tests/ros2/wire_test.cpp runs both):
//
//   wire_dump            one line per type and case:
//                          {"type": "<DDS type name>", "ros2_name": "pkg/msg/Type",
//                           "definition": "<Ros2Definition<T>::text>", "case": "<case>",
//                           "values": {<field tree>}, "cdr_hex": "<serialize_cdr bytes>"}
//   wire_dump --decode   reads lines {"type": ..., "case": ..., "cdr_hex": ...} on stdin, decodes
//                        each with mimic (deserialize_cdr) and prints {"type", "case", "values"}
//                        or {"type", "case", "error"}
//
// Field tree: mimic/record/json.hpp's to_json (objects, arrays, 64-bit integers as strings,
// doubles with 17 significant digits, which JavaScript's Number reads back exactly).
//
// Cases per type: "default" (T{}), "empty" (every scalar set, every sequence empty), three
// fill_nondefault seeds with 1, 3 and 5 sequence elements, and "edge": limits of each integer
// type, doubles that have no short decimal form (0.1, -1/3, pi), a subnormal, -0.0 and the
// largest double, strings of 0..7 characters and sequences of 0..3 elements (every padding).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "mimic/msg/introspect.hpp"
#include "mimic/msg/reflect.hpp"
#include "mimic/msg/ros2_definitions.hpp"
#include "mimic/record/cdr.hpp"
#include "mimic/record/json.hpp"

namespace {

using mimic::msg::IsArray;
using mimic::msg::IsVector;
using mimic::record::json_string;
using mimic::record::to_json;

// The "edge" case: every field from a cycle of awkward values.
struct FillEdge {
  uint64_t& n;

  template <class T>
  void operator()(const char*, T& value) const {
    set(value);
  }
  template <class T>
  void set(T& value) const {
    using U = std::remove_cv_t<T>;
    const uint64_t k = n++;
    if constexpr (std::is_same_v<U, std::string>) {
      value = std::string("abcdefg").substr(0, k % 8);
    } else if constexpr (std::is_same_v<U, bool>) {
      value = k % 2 == 0;
    } else if constexpr (std::is_floating_point_v<U>) {
      const U cycle[] = {static_cast<U>(0.1),
                         static_cast<U>(-1.0 / 3.0),
                         static_cast<U>(M_PI),
                         std::numeric_limits<U>::denorm_min(),
                         static_cast<U>(-0.0),
                         std::numeric_limits<U>::max(),
                         std::numeric_limits<U>::lowest(),
                         static_cast<U>(6.02214076e23)};
      value = cycle[k % std::size(cycle)];
    } else if constexpr (std::is_integral_v<U>) {
      const U cycle[] = {std::numeric_limits<U>::max(), std::numeric_limits<U>::min(),
                         static_cast<U>(std::numeric_limits<U>::max() / 3), static_cast<U>(1)};
      value = cycle[k % std::size(cycle)];
    } else if constexpr (std::is_enum_v<U>) {
      value = static_cast<U>(1);
    } else if constexpr (IsVector<U>::value) {
      value.resize(k % 4);
      for (auto& e : value) set(e);
    } else if constexpr (IsArray<U>::value) {
      for (auto& e : value) set(e);
    } else {
      mimic::msg::reflect(value, *this);
    }
  }
};

struct Case {
  const char* name;
  uint64_t seed;
  size_t elements;
};
constexpr Case kFilled[] = {
    {"empty", 7, 0}, {"seed0_3", 0, 3}, {"seed1000_1", 1000, 1}, {"seed77_5", 77, 5}};

std::string hex(const std::vector<uint8_t>& b) {
  static const char d[] = "0123456789abcdef";
  std::string s;
  s.reserve(b.size() * 2);
  for (const uint8_t x : b) {
    s += d[x >> 4];
    s += d[x & 15];
  }
  return s;
}

bool unhex(const std::string& s, std::vector<uint8_t>& out) {
  if (s.size() % 2 != 0) return false;
  out.clear();
  auto nib = [](char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (size_t i = 0; i < s.size(); i += 2) {
    const int hi = nib(s[i]), lo = nib(s[i + 1]);
    if (hi < 0 || lo < 0) return false;
    out.push_back(static_cast<uint8_t>(hi * 16 + lo));
  }
  return true;
}

template <class T>
void dump_one(const char* case_name, const T& m) {
  std::vector<uint8_t> cdr;
  mimic::record::serialize_cdr(m, cdr);
  std::cout << "{\"type\": " << json_string(mimic::msg::TypeName<T>::value)
            << ", \"ros2_name\": " << json_string(mimic::msg::Ros2Definition<T>::name)
            << ", \"definition\": " << json_string(mimic::msg::Ros2Definition<T>::text)
            << ", \"case\": " << json_string(case_name) << ", \"values\": " << to_json(m)
            << ", \"cdr_hex\": \"" << hex(cdr) << "\"}\n";
}

template <class T>
void dump_type() {
  dump_one("default", T{});
  for (const Case& c : kFilled) {
    T m;
    mimic::msg::fill_nondefault(m, c.seed, c.elements);
    dump_one(c.name, m);
  }
  T edge;
  uint64_t n = 0;
  FillEdge{n}.set(edge);
  dump_one("edge", edge);
}

template <class... Ts>
void dump_all(mimic::msg::TypeList<Ts...>) {
  (dump_type<Ts>(), ...);
}

// The string value of "key" in a one-line JSON object written by check.mjs (no escapes inside).
std::string field(const std::string& line, const std::string& key) {
  const std::string k = "\"" + key + "\"";
  auto at = line.find(k);
  if (at == std::string::npos) return "";
  at = line.find('"', line.find(':', at + k.size()));
  if (at == std::string::npos) return "";
  const auto end = line.find('"', at + 1);
  return end == std::string::npos ? "" : line.substr(at + 1, end - at - 1);
}

template <class T>
bool decode_as(const std::string& type, const std::vector<uint8_t>& cdr, std::string& json,
               std::string& error) {
  if (type != mimic::msg::TypeName<T>::value) return false;
  T m;
  if (mimic::record::deserialize_cdr(cdr.data(), cdr.size(), m, error)) json = to_json(m);
  return true;
}

template <class... Ts>
bool decode(mimic::msg::TypeList<Ts...>, const std::string& type, const std::vector<uint8_t>& cdr,
            std::string& json, std::string& error) {
  return (decode_as<Ts>(type, cdr, json, error) || ...);
}

int decode_lines() {
  std::string line;
  while (std::getline(std::cin, line)) {
    if (line.empty()) continue;
    const std::string type = field(line, "type"), case_name = field(line, "case");
    std::vector<uint8_t> cdr;
    std::string json, error;
    if (!unhex(field(line, "cdr_hex"), cdr))
      error = "cdr_hex is not hex";
    else if (!decode(mimic::msg::Ros2Messages{}, type, cdr, json, error))
      error = "not a ROS 2 type of mimic";
    std::cout << "{\"type\": " << json_string(type) << ", \"case\": " << json_string(case_name)
              << ", "
              << (error.empty() ? "\"values\": " + json : "\"error\": " + json_string(error))
              << "}\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "--decode") return decode_lines();
  if (!mode.empty()) {
    std::fprintf(stderr, "usage: wire_dump [--decode]\n");
    return 2;
  }
  dump_all(mimic::msg::Ros2Messages{});
  return 0;
}
