// Vendor-neutral parts of the facade: profiles, signals, sequence tracking, backend dispatch.
#include "mimic/core/dds.hpp"

#include "mimic/msg/all.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>

#include "mimic/core/log.hpp"
#include "mimic/msg/all.hpp"

#include "mimic/core/backend.hpp"

namespace mimic::dds {

const char* to_string(Vendor v) { return v == Vendor::fast ? "fast" : "cyclone"; }

Expected<Vendor> parse_vendor(const std::string& s) {
  if (s == "fast" || s == "fastdds" || s == "fastrtps") return Vendor::fast;
  if (s == "cyclone" || s == "cyclonedds") return Vendor::cyclone;
  return fail("unknown DDS vendor '" + s + "' (expected fast or cyclone)");
}

Vendor resolve_vendor(const DdsConfig& cfg) {
  std::string v = cfg.vendor;
  if (v == "auto") {
    const char* env = std::getenv("MIMIC_DDS");
    v = (env != nullptr && *env != '\0') ? env : "fast";
  }
  auto parsed = parse_vendor(v);
  if (!parsed) throw StartError(parsed.error().message);
  return *parsed;
}

namespace {
const std::vector<Qos>& profiles() {
  static const std::vector<Qos> all{Qos::sensor_stream(),   Qos::command(), Qos::state_latched(),
                                    Qos::event_latched(),   Qos::video(),   Qos::ros2_default(),
                                    Qos::ros2_sensor_data()};
  return all;
}
}  // namespace

const std::vector<std::string>& Qos::names() {
  static const std::vector<std::string> all = [] {
    std::vector<std::string> n;
    for (const Qos& q : profiles()) n.push_back(q.name);
    return n;
  }();
  return all;
}

Expected<Qos> Qos::by_name(const std::string& name) {
  for (const Qos& q : profiles()) {
    if (q.name == name) return q;
  }
  std::string expected;
  for (const auto& n : names()) expected += (expected.empty() ? "" : ", ") + n;
  return fail("unknown QoS profile '" + name + "' (expected one of " + expected + ")");
}

namespace detail {

void Signal::notify() {
  std::function<void()> cb;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_ = true;
    cb = callback_;
  }
  cv_.notify_all();
  if (cb) cb();
}

bool Signal::wait_until(int64_t deadline_mono_ns) {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!pending_) {
    const int64_t left = deadline_mono_ns - mono_now_ns();
    if (left <= 0) return false;
    cv_.wait_for(lock, std::chrono::nanoseconds(left));
  }
  pending_ = false;
  return true;
}

void Signal::set_callback(std::function<void()> cb) {
  std::lock_guard<std::mutex> lock(mutex_);
  callback_ = std::move(cb);
}

void SequenceTracker::observe(uint64_t writer_id, uint64_t seq) {
  ++received_;
  auto [it, inserted] = last_.try_emplace(writer_id, seq);
  if (inserted) return;  // the first sample of a writer sets the baseline
  const uint64_t last = it->second;
  if (seq > last) {
    gaps_ += seq - last - 1;
    it->second = seq;
  } else {
    ++out_of_order_;  // duplicate or older than the newest seen
  }
}

}  // namespace detail

std::string hex(const uint8_t* data, size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  s.reserve(2 * n);
  for (size_t i = 0; i < n; ++i) {
    s.push_back(digits[data[i] >> 4]);
    s.push_back(digits[data[i] & 15]);
  }
  return s;
}

uint64_t hash_bytes(const uint8_t* data, size_t n) {
  uint64_t h = 1469598103934665603ULL;  // FNV-1a
  for (size_t i = 0; i < n; ++i) {
    h ^= data[i];
    h *= 1099511628211ULL;
  }
  return h;
}

int effective_socket_buffer(int requested) {
  int limit = requested;
  for (const char* f : {"/proc/sys/net/core/rmem_max", "/proc/sys/net/core/wmem_max"}) {
    std::ifstream in(f);
    long v = 0;
    if (in >> v && v > 0 && v < limit) limit = static_cast<int>(v);
  }
  if (limit < requested) {
    static RateLimit once(3600);
    if (once.ready()) {
      log().warn(
          "dds.socket_buffer_bytes={} but the kernel allows {}; large samples may be lost. Raise "
          "it with "
          "`sysctl -w net.core.rmem_max={} net.core.wmem_max={}`",
          requested, limit, requested, requested);
    }
  }
  return limit;
}

Expected<std::string> interface_address(const std::string& name_or_address) {
  in_addr probe{};
  if (inet_pton(AF_INET, name_or_address.c_str(), &probe) == 1) return name_or_address;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return fail("getifaddrs failed");
  std::string found;
  for (ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_INET) continue;
    if (name_or_address != a->ifa_name) continue;
    char buf[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(a->ifa_addr)->sin_addr, buf, sizeof buf);
    found = buf;
    break;
  }
  freeifaddrs(list);
  if (found.empty()) return fail("network interface '" + name_or_address + "' has no IPv4 address");
  return found;
}

namespace {

std::string security_identity(const DdsConfig& cfg, const std::string& name) {
  return cfg.security.identity.empty() ? name : cfg.security.identity;
}

struct CheckedIdentity {
  std::string id;
  security::IdentityFiles files;  // absolute paths
  security::IdentityInfo info;
};

// The identity's files, verified (docs/security.md, "Start-up errors").
Expected<CheckedIdentity> check_security(const DdsConfig& cfg, const std::string& name) {
  const std::string id = security_identity(cfg, name);
  char* real = ::realpath(cfg.security.directory.c_str(), nullptr);
  if (real == nullptr)
    return fail("dds.security.directory '" + cfg.security.directory + "': " + std::strerror(errno) +
                " (create it with `mimic security init`)");
  const std::string dir = real;
  std::free(real);
  auto files = security::identity_files(dir, id);
  auto info = security::check_identity(files);
  if (!info) return fail("DDS-Security, identity '" + id + "': " + info.error().message);
  return CheckedIdentity{id, std::move(files), std::move(*info)};
}

// Why a secure participant could not create an endpoint on `topic`, if its permissions say so.
std::string access_hint(const DdsConfig& cfg, const std::string& name, const std::string& topic,
                        bool publish) {
  if (!cfg.security.enabled) return "";
  auto checked = check_security(cfg, name);
  if (!checked) return "";
  const auto& patterns = publish ? checked->info.publish : checked->info.subscribe;
  if (security::allowed(patterns, topic)) return "";
  std::string list;
  for (const auto& p : patterns) list += (list.empty() ? "" : " ") + p;
  return std::string("; DDS-Security access control: identity '") + checked->id + "' may not " +
         (publish ? "publish" : "subscribe to") + " '" + topic + "' (" +
         checked->files.permissions + " allows: " + (list.empty() ? "nothing" : list) + ")";
}

}  // namespace

Expected<std::shared_ptr<Participant>> Participant::create(const DdsConfig& cfg,
                                                           const std::string& name) {
  Vendor vendor{};
  try {
    vendor = resolve_vendor(cfg);
  } catch (const StartError& e) {
    return fail(e.what());
  }
  if (cfg.domain_id < 0 || cfg.domain_id > 232) return fail("dds.domain_id must be 0..232");
  std::optional<security::IdentityFiles> files;
  if (cfg.security.enabled) {
    auto checked = check_security(cfg, name);
    if (!checked) return fail(checked.error().message);
    const auto& [id, f, info] = *checked;
    log().info(
        "DDS-Security on: identity '{}' ({}), valid until {} UTC, {} publish / {} subscribe "
        "topic patterns",
        id, info.subject, info.not_after_utc, info.publish.size(), info.subscribe.size());
    if (info.vendor != to_string(vendor))
      log().warn(
          "DDS-Security: identity '{}' was issued for {} DDS but runs on {}: it authenticates "
          "with peers of its own vendor, but not with every peer of the other (re-issue it with "
          "`mimic security issue ... --vendor {}`; docs/security.md)",
          id, info.vendor, to_string(vendor), to_string(vendor));
    files = f;
  }
  const security::IdentityFiles* sec = files ? &*files : nullptr;
  auto backend = vendor == Vendor::fast ? make_fast_backend(cfg, name, sec)
                                        : make_cyclone_backend(cfg, name, sec);
  if (!backend) return fail(std::string(to_string(vendor)) + ": " + backend.error().message);
  return std::shared_ptr<Participant>(new Participant(cfg, name, vendor, std::move(*backend)));
}

// dds.ros2_graph: one ROS 2 node per participant, named after it, in the namespace "/" +
// dds.topic_namespace; its readers and writers listed by GID (ROS 2 Humble: the 16-byte GUID and 8
// zero bytes). Endpoints are added when they are created, never removed (a deleted endpoint stays
// listed until the participant ends; ROS 2's graph cache ignores GIDs it has not discovered).
struct Participant::Ros2Graph {
  std::mutex mutex;
  std::unique_ptr<detail::WriterImpl> writer;
  rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_ info;
};

namespace {

rmw_dds_common::msg::dds_::Gid_ to_gid(const std::array<uint8_t, 16>& guid) {
  rmw_dds_common::msg::dds_::Gid_ g;
  std::array<uint8_t, 24> data{};
  std::copy(guid.begin(), guid.end(), data.begin());
  g.data(data);
  return g;
}

// A ROS 2 name token: letters, digits and '_', not beginning with a digit.
std::string ros_token(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  if (out.empty() || std::isdigit(static_cast<unsigned char>(out[0]))) out = "_" + out;
  return out;
}

}  // namespace

Participant::Participant(DdsConfig cfg, std::string name, Vendor v, std::unique_ptr<Backend> b)
    : cfg_(std::move(cfg)), name_(std::move(name)), vendor_(v), backend_(std::move(b)) {
  if (!cfg_.ros2_graph) return;
  if (cfg_.security.enabled) {
    log().warn("dds.ros2_graph is off under DDS-Security (no role may write ros_discovery_info)");
    return;
  }
  using Info = rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_;
  graph_ = std::make_unique<Ros2Graph>();
  // rmw's own QoS for it: reliable, transient local, keep last 1 (a late joiner gets the last)
  graph_->writer = backend_->make_writer(
      type_support<Info>(), "ros_discovery_info",
      Qos{"ros2_graph", Qos::Reliability::reliable, Qos::Durability::transient_local, 1});
  graph_->info.gid(to_gid(backend_->guid()));
  rmw_dds_common::msg::dds_::NodeEntitiesInfo_ node;
  std::string ns;
  std::string token;
  for (size_t i = 0; i <= cfg_.topic_namespace.size(); ++i) {
    if (i == cfg_.topic_namespace.size() || cfg_.topic_namespace[i] == '/') {
      if (!token.empty()) ns += "/" + ros_token(token);
      token.clear();
    } else {
      token += cfg_.topic_namespace[i];
    }
  }
  node.node_namespace(ns.empty() ? "/" : ns);
  node.node_name(ros_token(name_));
  graph_->info.node_entities_info_seq({node});
  graph_->writer->write(&graph_->info);
}

void Participant::announce(const std::array<uint8_t, 16>& guid, bool writer) {
  if (!graph_) return;
  std::lock_guard<std::mutex> lock(graph_->mutex);
  auto& node = graph_->info.node_entities_info_seq()[0];
  (writer ? node.writer_gid_seq() : node.reader_gid_seq()).push_back(to_gid(guid));
  graph_->writer->write(&graph_->info);
}

Participant::~Participant() = default;

std::string Participant::full_topic(const std::string& topic) const {
  if (cfg_.topic_namespace.empty() || topic.rfind("rt/", 0) == 0) return topic;
  return cfg_.topic_namespace + "/" + topic;
}

std::unique_ptr<detail::WriterImpl> Participant::make_writer(const TypeSupport& ts,
                                                             const std::string& topic,
                                                             const Qos& qos) {
  try {
    auto w = backend_->make_writer(ts, topic, qos);
    announce(w->guid(), true);
    return w;
  } catch (const StartError& e) {
    throw StartError(e.what() + access_hint(cfg_, name_, topic, true));
  }
}

std::unique_ptr<detail::ReaderImpl> Participant::make_reader(
    const TypeSupport& ts, const std::string& topic, const Qos& qos,
    std::shared_ptr<detail::Signal> signal) {
  try {
    auto r = backend_->make_reader(ts, topic, qos, std::move(signal));
    announce(r->guid(), false);
    return r;
  } catch (const StartError& e) {
    throw StartError(e.what() + access_hint(cfg_, name_, topic, false));
  }
}

std::vector<DiscoveredParticipant> Participant::discovered_participants() const {
  return backend_->participants();
}
std::vector<DiscoveredEndpoint> Participant::discovered_endpoints() const {
  return backend_->endpoints();
}
uint64_t Participant::malformed_samples() const { return backend_->malformed(); }

}  // namespace mimic::dds
