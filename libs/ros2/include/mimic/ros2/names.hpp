#pragma once
// ROS 2 names and time on the wire (docs/ros2.md).
//
// A ROS 2 topic "/ns/name" is the DDS topic "rt/ns/name" (ROS 2's rmw layers prefix every topic
// with "rt/"). A relative ROS name ("name", "~" is not supported) is resolved in the namespace.
// The facade never prefixes "rt/" topics with dds.topic_namespace (mimic/core/dds.hpp).
#include <cstdint>
#include <optional>
#include <string>

#include "mimic/core/expected.hpp"
#include "mimic/ros2/msgs.hpp"

namespace mimic::ros2 {

// "/ns" or "" (the root); an error names what is wrong with it.
Expected<std::string> normalize_namespace(const std::string& ns);
// The fully qualified ROS 2 name ("/ns/name") of topic (absolute "/x/y" or relative "x/y") in
// namespace ns; an error when either is not a valid ROS 2 name (letters, digits, '_', '/'; no
// empty token, no token beginning with a digit, no trailing '/').
Expected<std::string> resolve_topic(const std::string& topic, const std::string& ns = "");
// The DDS topic ROS 2 uses for it: "rt" + resolve_topic(...).
Expected<std::string> dds_topic(const std::string& topic, const std::string& ns = "");
// The ROS 2 topic of a DDS topic ("rt/a/b" -> "/a/b"); nullopt when it is not a ROS 2 topic.
std::optional<std::string> ros_topic(const std::string& dds_topic);

// CLOCK_REALTIME nanoseconds <-> builtin_interfaces/Time (sec may be negative; nanosec < 1e9).
Time to_time(int64_t ns);
int64_t to_ns(const Time& t);
Duration to_duration(int64_t ns);
int64_t to_ns(const Duration& d);

}  // namespace mimic::ros2
