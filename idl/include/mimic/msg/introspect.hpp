#pragma once
// Generic operations on IDL messages through the generated reflect(): flatten to "path: value"
// lines (for printing and field-by-field comparison), and fill every field with a deterministic
// non-default value (for wire tests).
#include <array>
#include <cstdint>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mimic/msg/reflect.hpp"

namespace mimic::msg {

template <class T>
struct IsVector : std::false_type {};
template <class T, class A>
struct IsVector<std::vector<T, A>> : std::true_type {};
template <class T>
struct IsArray : std::false_type {};
template <class T, size_t N>
struct IsArray<std::array<T, N>> : std::true_type {};

using FieldList = std::vector<std::pair<std::string, std::string>>;

namespace detail {

inline uint64_t fnv1a(const uint8_t* p, size_t n) {
  uint64_t h = 1469598103934665603ULL;
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ULL;
  return h;
}

struct Flatten {
  FieldList& out;
  std::string prefix;
  size_t max_elements;  // longer sequences of primitives are summarised

  template <class T>
  void operator()(const char* name, T& value) const {
    visit(prefix.empty() ? std::string(name) : prefix + "." + name, value);
  }

  template <class T>
  void visit(const std::string& path, T& value) const {
    using U = std::remove_cv_t<T>;
    if constexpr (std::is_same_v<U, std::string>) {
      out.emplace_back(path, "\"" + value + "\"");
    } else if constexpr (std::is_same_v<U, bool>) {
      out.emplace_back(path, value ? "true" : "false");
    } else if constexpr (std::is_same_v<U, uint8_t> || std::is_same_v<U, int8_t> ||
                         std::is_same_v<U, char>) {
      out.emplace_back(path, std::to_string(static_cast<int>(value)));
    } else if constexpr (std::is_arithmetic_v<U>) {
      std::ostringstream s;
      s.precision(17);
      s << value;
      out.emplace_back(path, s.str());
    } else if constexpr (std::is_enum_v<U>) {
      out.emplace_back(path, std::to_string(static_cast<int64_t>(value)));
    } else if constexpr (IsVector<U>::value || IsArray<U>::value) {
      using E = typename U::value_type;
      if constexpr (std::is_same_v<E, uint8_t>) {
        std::ostringstream s;
        s << "<" << value.size() << " bytes, fnv1a " << std::hex
          << fnv1a(value.data(), value.size()) << ">";
        out.emplace_back(path, s.str());
        return;
      } else {
        out.emplace_back(path + ".size", std::to_string(value.size()));
        size_t i = 0;
        for (auto& e : value) {
          if (i >= max_elements) {
            out.emplace_back(path + "[...]", "(" + std::to_string(value.size() - i) + " more)");
            break;
          }
          visit(path + "[" + std::to_string(i++) + "]", e);
        }
      }
    } else {
      reflect(value, Flatten{out, path, max_elements});
    }
  }
};

struct Fill {
  uint64_t& counter;
  size_t elements;

  template <class T>
  void operator()(const char* name, T& value) const {
    (void)name;
    set(value, name);
  }
  template <class T>
  void set(T& value, const char* name) const {
    using U = std::remove_cv_t<T>;
    const uint64_t n = ++counter;
    if constexpr (std::is_same_v<U, std::string>) {
      value = std::string(name) + "-" + std::to_string(n);
    } else if constexpr (std::is_same_v<U, bool>) {
      value = true;
    } else if constexpr (std::is_floating_point_v<U>) {
      value = static_cast<U>(n) + static_cast<U>(0.25);
    } else if constexpr (std::is_integral_v<U>) {
      value = static_cast<U>(n % 100 + 1);
    } else if constexpr (std::is_enum_v<U>) {
      value = static_cast<U>(1);
    } else if constexpr (IsVector<U>::value) {
      value.resize(elements);
      for (auto& e : value) set(e, name);
    } else if constexpr (IsArray<U>::value) {
      for (auto& e : value) set(e, name);
    } else {
      reflect(value, Fill{counter, elements});
    }
  }
};

}  // namespace detail

// Every field as ("header.seq", "42") pairs, in IDL order. Byte sequences become a size + hash.
template <class T>
FieldList flatten(const T& msg, size_t max_elements = SIZE_MAX) {
  FieldList out;
  reflect(const_cast<T&>(msg), detail::Flatten{out, "", max_elements});
  return out;
}

// Sets every field to a deterministic non-default value; sequences get `elements` entries.
template <class T>
void fill_nondefault(T& msg, uint64_t seed = 0, size_t elements = 3) {
  uint64_t counter = seed;
  reflect(msg, detail::Fill{counter, elements});
}

// Field-by-field differences between two messages ("path: a != b"), empty when equal.
template <class T>
std::vector<std::string> diff(const T& a, const T& b) {
  const FieldList fa = flatten(a), fb = flatten(b);
  std::vector<std::string> out;
  const size_t n = std::max(fa.size(), fb.size());
  for (size_t i = 0; i < n; ++i) {
    if (i >= fa.size() || i >= fb.size()) {
      out.push_back("field count differs: " + std::to_string(fa.size()) + " vs " +
                    std::to_string(fb.size()));
      break;
    }
    if (fa[i] != fb[i])
      out.push_back(fa[i].first + ": " + fa[i].second + " != " + fb[i].first + ": " + fb[i].second);
  }
  return out;
}

// Prints a message as indented "path: value" lines.
template <class T>
std::string to_text(const T& msg, size_t max_elements = 8) {
  std::string s;
  for (const auto& [k, v] : flatten(msg, max_elements)) s += k + ": " + v + "\n";
  return s;
}

}  // namespace mimic::msg
