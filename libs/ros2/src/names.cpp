#include "mimic/ros2/names.hpp"

#include <cctype>

namespace mimic::ros2 {
namespace {

// "/a/b" (absolute, normalised) -> "" or what is wrong with it
std::string check_name(const std::string& name) {
  if (name.empty() || name[0] != '/') return "must begin with '/'";
  if (name.size() > 1 && name.back() == '/') return "must not end with '/'";
  size_t token_start = 1;
  for (size_t i = 1; i <= name.size(); ++i) {
    if (i == name.size() || name[i] == '/') {
      if (i == token_start && name.size() > 1) return "has an empty token ('//')";
      if (i > token_start && std::isdigit(static_cast<unsigned char>(name[token_start])))
        return "has a token beginning with a digit";
      token_start = i + 1;
      continue;
    }
    const auto c = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(c) && c != '_')
      return std::string("has the character '") + name[i] + "' (letters, digits, '_', '/' only)";
  }
  return "";
}

}  // namespace

Expected<std::string> normalize_namespace(const std::string& ns) {
  if (ns.empty() || ns == "/") return std::string();
  std::string n = ns[0] == '/' ? ns : "/" + ns;
  if (n.size() > 1 && n.back() == '/') n.pop_back();  // "robot1/" as "/robot1"
  if (const auto why = check_name(n); !why.empty())
    return fail("ROS 2 namespace '" + ns + "' " + why);
  return n;
}

Expected<std::string> resolve_topic(const std::string& topic, const std::string& ns) {
  if (topic.empty()) return fail("ROS 2 topic name is empty");
  if (topic[0] == '~')
    return fail("ROS 2 topic '" + topic + "': private names (~) are not supported");
  std::string full;
  if (topic[0] == '/') {
    full = topic;
  } else {
    auto n = normalize_namespace(ns);
    if (!n) return n;
    full = *n + "/" + topic;
  }
  if (const auto why = check_name(full); !why.empty())
    return fail("ROS 2 topic '" + topic + "' " + why);
  if (full == "/") return fail("ROS 2 topic name '/' names no topic");
  return full;
}

Expected<std::string> dds_topic(const std::string& topic, const std::string& ns) {
  auto r = resolve_topic(topic, ns);
  if (!r) return r;
  return "rt" + *r;
}

std::optional<std::string> ros_topic(const std::string& dds) {
  if (dds.rfind("rt/", 0) != 0 || dds.size() <= 3) return std::nullopt;
  return dds.substr(2);
}

Time to_time(int64_t ns) {
  int64_t sec = ns / 1'000'000'000;
  int64_t rem = ns % 1'000'000'000;
  if (rem < 0) {
    rem += 1'000'000'000;
    --sec;
  }
  Time t;
  t.sec(static_cast<int32_t>(sec));
  t.nanosec(static_cast<uint32_t>(rem));
  return t;
}

int64_t to_ns(const Time& t) {
  return static_cast<int64_t>(t.sec()) * 1'000'000'000 + static_cast<int64_t>(t.nanosec());
}

Duration to_duration(int64_t ns) {
  const Time t = to_time(ns);
  Duration d;
  d.sec(t.sec());
  d.nanosec(t.nanosec());
  return d;
}

int64_t to_ns(const Duration& d) {
  return static_cast<int64_t>(d.sec()) * 1'000'000'000 + static_cast<int64_t>(d.nanosec());
}

}  // namespace mimic::ros2
