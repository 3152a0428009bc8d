#pragma once
// mimic's DDS facade: Participant, Writer<T>, Reader<T>, named QoS profiles, and the one
// deployment-level DDS configuration. Two backends (Fast DDS, Cyclone DDS) sit behind it, chosen
// at run time by `dds.vendor` or the MIMIC_DDS environment variable. No vendor header is included
// here: T is an IDL-generated class and its TypeSupport is linked from mimic_msgs.
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include "mimic/core/clock.hpp"
#include "mimic/core/expected.hpp"
#include "mimic/core/type_support.hpp"

namespace mimic::dds {

enum class Vendor { fast, cyclone };

const char* to_string(Vendor v);
Expected<Vendor> parse_vendor(const std::string& s);

// DDS-Security (docs/security.md): the vendors' builtin plugins (PKI-DH authentication,
// Access-Permissions, AES-GCM-GMAC) with the files `mimic security init|issue` writes:
//   <directory>/public/{identity_ca.pem, permissions_ca.pem, governance.p7s, crl.pem}
//   <directory>/identities/<identity>/{cert.pem, key.pem, permissions.p7s}
// Off by default (a single trusted host); the multi-host deploy profile turns it on.
struct DdsSecurity {
  bool enabled = false;
  std::string directory = "/etc/mimic/security";
  std::string identity;  // the identity's name; empty = the participant's (node's) name
};

// Deployment-level DDS settings, mapped to both vendors (docs/dds.md). The defaults keep all
// traffic on loopback without multicast, which works on any single host.
struct DdsConfig {
  std::string vendor = "auto";  // "fast", "cyclone", or "auto" (= $MIMIC_DDS, else "fast")
  int domain_id = 0;
  std::string topic_namespace;                  // optional prefix: "<ns>/<topic>"
  std::vector<std::string> interfaces{"lo"};    // interface names or IPv4 addresses; empty = all
  bool multicast = false;                       // multicast discovery and data
  std::vector<std::string> peers{"127.0.0.1"};  // unicast discovery peers (IPv4 or host names)
  int max_participants_per_peer = 16;           // participant indices probed on each peer
  std::string discovery_server;       // "ip:port" of a Fast DDS discovery server (Fast only)
  bool shared_memory = true;          // Fast DDS SHM transport (Cyclone: see docs/dds.md)
  int socket_buffer_bytes = 4 << 20;  // UDP send/receive buffers
  int max_message_bytes = 65500;      // largest RTPS datagram; 1472 avoids IP fragmentation
  double lease_duration_s = 5.0;      // a peer that stops announcing itself is dropped after this
  // Announce this participant as a ROS 2 node (ROS 2 Humble's graph: "enclave=/;" user data and a
  // rmw_dds_common ParticipantEntitiesInfo on ros_discovery_info), so `ros2 node list` shows it;
  // docs/ros2.md. Off under DDS-Security (mimic's permissions grant no ROS 2 topics).
  bool ros2_graph = false;
  DdsSecurity security;
};

Vendor resolve_vendor(const DdsConfig& cfg);  // applies "auto"; throws StartError if invalid

// The Cyclone DDS configuration (XML) the facade gives a Cyclone domain for `cfg`; external Cyclone
// tools (ddsperf through CYCLONEDDS_URI) get the same one to join the same deployment.
std::string cyclone_config_xml(const DdsConfig& cfg);

// Named QoS profiles, defined once and mapped to both vendors in the backends.
struct Qos {
  enum class Reliability { best_effort, reliable };
  enum class Durability { volatile_, transient_local };
  std::string name;
  Reliability reliability = Reliability::best_effort;
  Durability durability = Durability::volatile_;
  int depth = 1;  // KEEP_LAST depth
  // DDS lifespan: a sample not taken within this long after it was written expires in the reader
  // caches (both vendors; set on the writer, and on Fast DDS readers too; the expiry counts from
  // the source timestamp, so the hosts' clocks must be in sync); 0 = infinite
  double lifespan_s = 0;
  Qos with_lifespan(double s) const {
    Qos q = *this;
    q.lifespan_s = s;
    return q;
  }

  // High-rate sensor samples: newest wins, a lost sample is not repaired.
  static Qos sensor_stream() {
    return {"sensor_stream", Reliability::best_effort, Durability::volatile_, 4};
  }
  // Commands that must all arrive, in order.
  static Qos command() { return {"command", Reliability::reliable, Durability::volatile_, 16}; }
  // Latched state: a late joiner gets the last value.
  static Qos state_latched() {
    return {"state_latched", Reliability::reliable, Durability::transient_local, 1};
  }
  // Events that must all arrive, in order, also from several writers within one reader loop, and
  // reach a late joiner (the last 32): the e-stop (an engage is never collapsed into a later
  // reset).
  static Qos event_latched() {
    return {"event_latched", Reliability::reliable, Durability::transient_local, 32};
  }
  // Large data / video: newest frame wins, never queued.
  static Qos video() { return {"video", Reliability::best_effort, Durability::volatile_, 1}; }
  // ROS 2's defaults (rmw_qos_profile_default): reliable, volatile, keep last 10 (docs/ros2.md).
  static Qos ros2_default() {
    return {"ros2_default", Reliability::reliable, Durability::volatile_, 10};
  }
  // ROS 2's sensor-data profile (rmw_qos_profile_sensor_data): best effort, volatile, keep last 5.
  static Qos ros2_sensor_data() {
    return {"ros2_sensor_data", Reliability::best_effort, Durability::volatile_, 5};
  }
  static Expected<Qos> by_name(const std::string& name);
  static const std::vector<std::string>& names();  // of the profiles above, for config validation
};

struct DiscoveredEndpoint {
  std::string topic;
  std::string type;
  bool is_writer = false;
  std::string participant_key;  // GUID prefix, hex
};

struct DiscoveredParticipant {
  std::string key;  // GUID prefix, hex
  std::string name;
  std::string user_data;  // USER_DATA QoS (ROS 2 participants: "enclave=/;")
};

namespace detail {

// What a backend gives a writer / reader; implemented in libs/core/src.
class WriterImpl {
 public:
  virtual ~WriterImpl() = default;
  virtual bool write(const void* sample) = 0;
  virtual size_t matched() const = 0;
  virtual bool wait_for_acks(int64_t timeout_ns) = 0;
  virtual std::array<uint8_t, 16> guid() const = 0;  // the DDS GUID (prefix + entity id)
};

class ReaderImpl {
 public:
  virtual ~ReaderImpl() = default;
  // Takes the oldest unread sample into *sample (a T); writer_id identifies its writer.
  virtual bool take_one(void* sample, uint64_t& writer_id) = 0;
  virtual bool has_data() = 0;
  virtual size_t matched() const = 0;
  // Samples that arrived but could not be deserialised (dropped, never handed out).
  virtual uint64_t malformed() const = 0;
  virtual std::array<uint8_t, 16> guid() const = 0;
};

// Wakes waiting readers; the middleware's listener only calls notify().
class Signal {
 public:
  void notify();
  // Waits until notified or the deadline (monotonic ns) passes; returns false on timeout.
  bool wait_until(int64_t deadline_mono_ns);
  void set_callback(std::function<void()> cb);

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool pending_ = false;
  std::function<void()> callback_;
};

// Per-writer sequence tracking: counts gaps, duplicates and out-of-order samples.
class SequenceTracker {
 public:
  void observe(uint64_t writer_id, uint64_t seq);
  uint64_t gaps() const { return gaps_; }
  uint64_t out_of_order() const { return out_of_order_; }
  uint64_t received() const { return received_; }

 private:
  std::unordered_map<uint64_t, uint64_t> last_;
  uint64_t gaps_ = 0;
  uint64_t out_of_order_ = 0;
  uint64_t received_ = 0;
};

template <class T, class = void>
struct HasHeader : std::false_type {};
template <class T>
struct HasHeader<T, std::void_t<decltype(std::declval<T&>().header().seq())>> : std::true_type {};

}  // namespace detail

template <class T>
class Writer {
 public:
  Writer(std::unique_ptr<detail::WriterImpl> impl, std::string topic)
      : impl_(std::move(impl)), topic_(std::move(topic)) {}

  // Sets header.seq (per writer, from 1) and header.publish_stamp_ns, then publishes.
  // header.source_stamp_ns is the caller's: the capture stamp of the originating sample.
  bool write(T& msg) {
    if constexpr (detail::HasHeader<T>::value) {
      msg.header().seq(++seq_);
      msg.header().publish_stamp_ns(wall_now_ns());
    }
    return impl_->write(&msg);
  }
  // The same with the publish stamp given: a fixed-step stage (safety filter, robot adapter) stamps
  // its output with the time of the step that computed it (wall clock, read with the step's
  // monotonic time), so intervals between stamps are the intervals it computed over, not those
  // plus scheduling delay before the write.
  bool write(T& msg, int64_t publish_stamp_ns) {
    if constexpr (detail::HasHeader<T>::value) {
      msg.header().seq(++seq_);
      msg.header().publish_stamp_ns(publish_stamp_ns);
    }
    return impl_->write(&msg);
  }
  // Publishes msg as it is, keeping its header (for relays and replays of recorded samples).
  bool write_verbatim(const T& msg) { return impl_->write(&msg); }

  size_t matched_readers() const { return impl_->matched(); }
  // Polls until at least n readers are matched; false on timeout.
  bool wait_for_readers(size_t n, std::chrono::milliseconds timeout) const {
    const int64_t deadline = mono_now_ns() + timeout.count() * 1'000'000LL;
    while (impl_->matched() < n) {
      if (mono_now_ns() > deadline) return false;
      struct timespec ts {
        0, 5'000'000
      };
      nanosleep(&ts, nullptr);
    }
    return true;
  }
  // Reliable writers: waits until every matched reader acknowledged what was written (e.g. a last
  // message before shutdown); false on timeout. Best-effort writers return at once.
  bool flush(std::chrono::milliseconds timeout) {
    return impl_->wait_for_acks(timeout.count() * 1'000'000LL);
  }
  const std::string& topic() const { return topic_; }
  uint64_t sequence() const { return seq_; }

 private:
  std::unique_ptr<detail::WriterImpl> impl_;
  std::string topic_;
  uint64_t seq_ = 0;
};

template <class T>
class Reader {
 public:
  Reader(std::unique_ptr<detail::ReaderImpl> impl, std::shared_ptr<detail::Signal> signal,
         std::string topic)
      : impl_(std::move(impl)), signal_(std::move(signal)), topic_(std::move(topic)) {}

  // Takes everything queued and returns the newest sample, if any.
  std::optional<T> take_latest() {
    std::optional<T> out;
    T sample;
    while (take_into(sample)) out = std::move(sample);
    return out;
  }
  // Takes up to max queued samples, oldest first.
  std::vector<T> take_all(size_t max = SIZE_MAX) {
    std::vector<T> out;
    T sample;
    while (out.size() < max && take_into(sample)) out.push_back(std::move(sample));
    return out;
  }
  // Takes the oldest queued sample into out; false when there is none.
  bool take_next(T& out) { return take_into(out); }

  // Waits until data is available or the timeout passes; true when data is available.
  bool wait(std::chrono::nanoseconds timeout) {
    const int64_t deadline = mono_now_ns() + timeout.count();
    while (!impl_->has_data()) {
      if (!signal_->wait_until(deadline)) return impl_->has_data();
    }
    return true;
  }
  // cb runs on a middleware thread when data arrives: it must only signal, enqueue, or run a
  // bounded, non-blocking node step through StepDriver (step_driver.hpp), never wait.
  void on_data(std::function<void()> cb) { signal_->set_callback(std::move(cb)); }

  size_t matched_writers() const { return impl_->matched(); }
  uint64_t received() const { return seq_.received(); }
  uint64_t gaps() const { return seq_.gaps(); }
  uint64_t out_of_order() const { return seq_.out_of_order(); }
  // Samples dropped because their bytes did not deserialise as T (corrupt, or another type).
  uint64_t malformed() const { return impl_->malformed(); }
  const std::string& topic() const { return topic_; }

 private:
  bool take_into(T& sample) {
    uint64_t writer_id = 0;
    if (!impl_->take_one(&sample, writer_id)) return false;
    if constexpr (detail::HasHeader<T>::value) seq_.observe(writer_id, sample.header().seq());
    return true;
  }
  std::unique_ptr<detail::ReaderImpl> impl_;
  std::shared_ptr<detail::Signal> signal_;
  std::string topic_;
  detail::SequenceTracker seq_;
};

class Participant {
 public:
  class Backend;  // vendor-specific, in libs/core/src
  static Expected<std::shared_ptr<Participant>> create(const DdsConfig& cfg,
                                                       const std::string& name);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  // Topic names are relative: "robot/joint_command" becomes "<ns>/robot/joint_command" when a
  // namespace is configured. ROS 2 topics ("rt/...", ROS 2's DDS names: mimic/ros2/names.hpp) are
  // never prefixed: their namespace is the ROS one, inside the name. Throws StartError when the
  // endpoint cannot be created.
  template <class T>
  std::unique_ptr<Writer<T>> writer(const std::string& topic, const Qos& qos) {
    const std::string full = full_topic(topic);
    return std::make_unique<Writer<T>>(make_writer(type_support<T>(), full, qos), full);
  }
  template <class T>
  std::unique_ptr<Reader<T>> reader(const std::string& topic, const Qos& qos) {
    const std::string full = full_topic(topic);
    auto signal = std::make_shared<detail::Signal>();
    auto impl = make_reader(type_support<T>(), full, qos, signal);
    return std::make_unique<Reader<T>>(std::move(impl), std::move(signal), full);
  }

  std::string full_topic(const std::string& topic) const;
  Vendor vendor() const { return vendor_; }
  const DdsConfig& config() const { return cfg_; }
  const std::string& name() const { return name_; }
  std::vector<DiscoveredParticipant> discovered_participants() const;
  std::vector<DiscoveredEndpoint> discovered_endpoints() const;
  // Undecodable samples dropped by all readers of this participant so far (health counter
  // dds_malformed).
  uint64_t malformed_samples() const;

 private:
  Participant(DdsConfig cfg, std::string name, Vendor v, std::unique_ptr<Backend> b);
  std::unique_ptr<detail::WriterImpl> make_writer(const TypeSupport& ts, const std::string& topic,
                                                  const Qos& qos);
  std::unique_ptr<detail::ReaderImpl> make_reader(const TypeSupport& ts, const std::string& topic,
                                                  const Qos& qos,
                                                  std::shared_ptr<detail::Signal> signal);
  struct Ros2Graph;  // dds.ros2_graph: this participant's ROS 2 node announcement (dds.cpp)
  void announce(const std::array<uint8_t, 16>& guid, bool writer);
  DdsConfig cfg_;
  std::string name_;
  Vendor vendor_;
  std::unique_ptr<Backend> backend_;
  std::unique_ptr<Ros2Graph> graph_;
};

}  // namespace mimic::dds
