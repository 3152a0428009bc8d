#pragma once
// Isolation for tests that share a host with other test runs: every test process puts its topics
// under its own namespace ("t<pid>"), so concurrent runs on the same DDS domain never cross.
#include <unistd.h>

#include <string>
#include <vector>

namespace mimic::test {
inline std::string topic_namespace() { return "t" + std::to_string(getpid()); }
inline std::string namespace_arg() { return "dds.topic_namespace=" + topic_namespace(); }

// Command line of a mimic node on the given vendor, domain and topic namespace, with a fast health
// period, followed by extra arguments.
inline std::vector<std::string> node_args(const std::string& exe, const std::string& vendor,
                                          int domain, const std::string& ns,
                                          std::vector<std::string> extra = {}) {
  std::vector<std::string> a{exe,
                             "--set",
                             "dds.vendor=" + vendor,
                             "--set",
                             "dds.domain_id=" + std::to_string(domain),
                             "--set",
                             "dds.topic_namespace=" + ns,
                             "--set",
                             "health_period_s=0.1"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}
// The same for a named instance (config key "name") on the test's own topic namespace, vendor
// chosen by $MIMIC_DDS.
inline std::vector<std::string> named_node_args(const std::string& exe, const std::string& name,
                                                int domain, std::vector<std::string> extra = {}) {
  extra.insert(extra.begin(), {"--set", "name=" + name});
  return node_args(exe, "auto", domain, topic_namespace(), std::move(extra));
}
}  // namespace mimic::test
