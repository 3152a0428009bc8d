#pragma once
// Isolation for tests that share a host with other test runs: every test process puts its topics
// under its own namespace ("t<pid>"), so concurrent runs on the same DDS domain never cross.
#include <unistd.h>

#include <string>

namespace mimic::test {
inline std::string topic_namespace() { return "t" + std::to_string(getpid()); }
inline std::string namespace_arg() { return "dds.topic_namespace=" + topic_namespace(); }
}  // namespace mimic::test
