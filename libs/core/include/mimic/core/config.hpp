#pragma once
// Typed configuration: a struct with in-class defaults is the source of truth. It lists its
// fields once, in `template <class V> void visit(V& v)`:
//
//   struct Config {
//     int port = 9763;
//     DdsConfig dds;
//     template <class V> void visit(V& v) {
//       v("port", port, "UDP port", Range{1, 65535});
//       v.section("dds", dds);
//     }
//   };
//
// YAML files and `--set key=value` overlay it through the same visitor; an unknown key or an
// out-of-range value is an error that names the key ("dds.domain_id: 400 is outside 0..232").
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "mimic/core/dds.hpp"
#include "mimic/core/expected.hpp"

namespace mimic::config {

struct Range {
  double lo;
  double hi;
};
struct OneOf {
  std::vector<std::string> values;
};
struct NoCheck {};

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace mimic::config

namespace mimic::dds {
template <class V>
void visit_dds_config(DdsConfig& c, V& v) {
  using config::OneOf;
  using config::Range;
  v("vendor", c.vendor, "fast | cyclone | auto (= $MIMIC_DDS, else fast)",
    OneOf{{"auto", "fast", "cyclone"}});
  v("domain_id", c.domain_id, "DDS domain id", Range{0, 232});
  v("topic_namespace", c.topic_namespace,
    "prefix for every topic name (several robots on one domain)");
  v("interfaces", c.interfaces, "network interfaces (names or IPv4 addresses); empty = all");
  v("multicast", c.multicast, "multicast discovery and data");
  v("peers", c.peers, "unicast discovery peers (IPv4 addresses or host names)");
  v("max_participants_per_peer", c.max_participants_per_peer, "participant indices probed per peer",
    Range{1, 120});
  v("discovery_server", c.discovery_server, "Fast DDS discovery server ip:port (Fast DDS only)");
  v("shared_memory", c.shared_memory, "Fast DDS shared-memory transport between local processes");
  v("socket_buffer_bytes", c.socket_buffer_bytes, "UDP socket send/receive buffer size",
    Range{65536, 1 << 30});
  v("max_message_bytes", c.max_message_bytes,
    "largest RTPS datagram (1472 avoids IP fragmentation)", Range{1024, 65500});
  v("lease_duration_s", c.lease_duration_s,
    "a peer that vanishes (killed, link cut) is unmatched after this", Range{0.5, 3600});
  v("ros2_graph", c.ros2_graph,
    "announce this process as a ROS 2 node (ros_discovery_info), so `ros2 node list` shows it "
    "(docs/ros2.md)");
  v.section("security", c.security,
            "DDS-Security: authentication, access control, encryption (docs/security.md)");
}
template <class V>
void visit_dds_security(DdsSecurity& c, V& v) {
  v("enabled", c.enabled, "authenticate, authorise and encrypt with the vendors' builtin plugins");
  v("directory", c.directory,
    "deployment directory written by `mimic security init` (public/, identities/<name>/)");
  v("identity", c.identity, "identity name under identities/; empty = this process's node name");
}
}  // namespace mimic::dds

namespace mimic::config {

// A section is any struct with a member visit(v), or DdsConfig (whose fields are listed above).
template <class S, class V>
auto visit_struct(S& s, V& v) -> decltype(s.visit(v)) {
  return s.visit(v);
}
template <class V>
void visit_struct(dds::DdsConfig& s, V& v) {
  dds::visit_dds_config(s, v);
}
template <class V>
void visit_struct(dds::DdsSecurity& s, V& v) {
  dds::visit_dds_security(s, v);
}

namespace detail {
inline std::string join(const std::string& prefix, const char* key) {
  return prefix.empty() ? std::string(key) : prefix + "." + key;
}
template <class T>
std::string describe_range(const Range& r) {
  std::ostringstream s;
  s << r.lo << ".." << r.hi;
  return s.str();
}
template <class T>
void check(const std::string& path, const T& value, const NoCheck&) {
  (void)path, (void)value;
}
template <class T>
void check(const std::string& path, const T& value, const Range& r) {
  if constexpr (std::is_arithmetic_v<T>) {
    const double d = static_cast<double>(value);
    if (!std::isfinite(d) || d < r.lo || d > r.hi) {
      std::ostringstream s;
      s << path << ": " << value << " is outside " << describe_range<T>(r);
      throw ConfigError(s.str());
    }
  } else {
    for (const auto& x : value) check(path, x, r);
  }
}
// A map's values, each under its key ("jump.joint_overrides.LHand: 20 is outside 0.001..10").
template <class T>
void check(const std::string& path, const std::map<std::string, T>& value, const Range& r) {
  for (const auto& [k, x] : value) check(path + "." + k, x, r);
}
inline void check(const std::string& path, const std::string& value, const OneOf& o) {
  for (const auto& v : o.values) {
    if (v == value) return;
  }
  std::string all;
  for (const auto& v : o.values) all += (all.empty() ? "" : ", ") + v;
  throw ConfigError(path + ": '" + value + "' is not one of " + all);
}
}  // namespace detail

// Overlays a YAML map onto a config struct; records unknown keys as errors.
class YamlApply {
 public:
  YamlApply(const YAML::Node& node, std::string prefix = "")
      : node_(node), prefix_(std::move(prefix)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) {
      throw ConfigError((prefix_.empty() ? std::string("config") : prefix_) +
                        ": expected a map of keys");
    }
  }

  template <class T, class Check = NoCheck>
  void operator()(const char* key, T& value, const char* help = "", const Check& chk = {}) {
    (void)help;
    known_.insert(key);
    if (!node_ || node_.IsNull()) return;
    const YAML::Node v = node_[key];
    if (!v) return;
    const std::string path = detail::join(prefix_, key);
    T parsed{};
    try {
      parsed = v.as<T>();
    } catch (const YAML::Exception&) {
      throw ConfigError(path + ": cannot read '" + YAML::Dump(v) + "' as " + type_name<T>());
    }
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(parsed)) throw ConfigError(path + ": must be a finite number");
    }
    detail::check(path, parsed, chk);
    value = std::move(parsed);
  }

  template <class S>
  void section(const char* key, S& sub, const char* help = "") {
    (void)help;
    known_.insert(key);
    if (!node_ || node_.IsNull()) return;
    YamlApply child(node_[key], detail::join(prefix_, key));
    visit_struct(sub, child);
    child.finish();
  }

  // Call after visiting: throws on the first key the struct does not have.
  void finish() const {
    if (!node_ || node_.IsNull()) return;
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (known_.count(k) == 0)
        throw ConfigError("unknown config key '" + detail::join(prefix_, k.c_str()) + "'");
    }
  }

 private:
  template <class T>
  static const char* type_name() {
    if constexpr (std::is_same_v<T, bool>)
      return "a boolean";
    else if constexpr (std::is_integral_v<T>)
      return "an integer";
    else if constexpr (std::is_floating_point_v<T>)
      return "a number";
    else if constexpr (std::is_same_v<T, std::string>)
      return "a string";
    else if constexpr (is_map<T>::value)
      return "a map";
    else
      return "a list";
  }
  template <class T>
  struct is_map : std::false_type {};
  template <class K, class U>
  struct is_map<std::map<K, U>> : std::true_type {};
  YAML::Node node_;
  std::string prefix_;
  std::set<std::string> known_;
};

// Writes a config struct as YAML, with each field's help as a comment.
class YamlEmit {
 public:
  explicit YamlEmit(YAML::Emitter& out) : out_(out) {}
  template <class T, class Check = NoCheck>
  void operator()(const char* key, T& value, const char* help = "", const Check& = {}) {
    out_ << YAML::Key << key << YAML::Value;
    if constexpr (std::is_same_v<T, std::vector<std::string>> ||
                  std::is_same_v<T, std::vector<double>> || std::is_same_v<T, std::vector<int>> ||
                  std::is_same_v<T, std::map<std::string, double>> ||
                  std::is_same_v<T, std::map<std::string, std::string>>) {
      out_ << YAML::Flow << value;
    } else {
      out_ << value;
    }
    if (help != nullptr && *help != '\0') out_ << YAML::Comment(help);
  }
  template <class S>
  void section(const char* key, S& sub, const char* help = "") {
    out_ << YAML::Key << key;
    if (help != nullptr && *help != '\0') out_ << YAML::Comment(help);
    out_ << YAML::Value << YAML::BeginMap;
    visit_struct(sub, *this);
    out_ << YAML::EndMap;
  }

 private:
  YAML::Emitter& out_;
};

template <class C>
void apply_yaml(C& cfg, const YAML::Node& node) {
  YamlApply v(node);
  visit_struct(cfg, v);
  v.finish();
}

template <class C>
std::string to_yaml(C& cfg) {
  YAML::Emitter out;
  out.SetDoublePrecision(
      15);  // 0.3, not 0.29999999999999999 (15 digits round-trip every decimal literal)
  out << YAML::BeginMap;
  YamlEmit v(out);
  visit_struct(cfg, v);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

// Turns "a.b.c=value" into the YAML map {a: {b: {c: value}}}; the value is parsed as YAML
// (so "[1, 2]" is a list and "true" a boolean).
YAML::Node parse_set(const std::string& assignment);

// Loads a YAML file; throws ConfigError naming the file on a syntax error.
YAML::Node load_file(const std::string& path);

}  // namespace mimic::config
