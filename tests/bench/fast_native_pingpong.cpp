// fast_native_pingpong: the vendor baseline for the facade's Fast DDS backend.
//
// A round-trip ping-pong written directly against the Fast DDS 2.9 DCPS API, without the mimic
// facade, so that `mimic ping`/`mimic pong` over the Fast backend can be compared with what Fast
// DDS itself does with the same settings. It uses the fastddsgen-generated mimic::msg::Probe and
// ProbePubSubType from mimic_msgs and the transport and QoS of libs/core/src/fastdds_backend.cpp:
//   - UDPv4 (interface whitelist 127.0.0.1, 4 MB socket buffers, 65500 B max message) + SHM,
//     no builtin transports, no multicast (explicit unicast locators), unicast initial peers
//     127.0.0.1 for participant indices 0..15;
//   - writer/reader: RELIABLE, VOLATILE, KEEP_LAST 16 (= Qos::command()), data sharing off,
//     PREALLOCATED_WITH_REALLOC, synchronous publication.
// The topics are the ones `mimic ping` uses ("mimic/probe/ping[/<channel>]", ".../pong[/...]").
//
//   fast_native_pingpong pong --domain D [--channel C] [--handoff] [--no-shm] [--best-effort]
//   fast_native_pingpong ping --domain D [--channel C] [--size B] [--count N] [--warmup W]
//                             [--rate HZ] [--reply-timeout S] [--discovery-timeout S] [--handoff]
//                             [--no-shm]
//                             [--best-effort]
//
// By default both roles work the idiomatic Fast DDS way: the pong echoes from the reader's
// on_data_available() and the ping stamps the reply there (like Fast DDS's own LatencyTest and
// Cyclone's ddsperf). With --handoff the listener only wakes an application thread that takes
// (and, for pong, writes) -- the threading the mimic facade imposes ("callbacks only signal").
// --no-shm drops the SHM transport (UDPv4 only; = dds.shared_memory=false), for comparison only.
// --best-effort: BEST_EFFORT, keep-last 4 (= Qos::sensor_stream(), the control path's QoS).
//
// The ping prints the same line as `mimic ping`:
//   probes N payload B B: received R lost L | round trip us: min .. p50 .. p90 .. p99 .. max ..
// It never judges the figures; exit status is 0 when at least one probe was answered.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "common.h"
#include "commonPubSubTypes.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;
using RC = eprosima::fastrtps::types::ReturnCode_t;

constexpr int kSocketBuffer = 4 << 20;  // DdsConfig::socket_buffer_bytes
constexpr int kMaxMessage = 65500;      // DdsConfig::max_message_bytes
constexpr int kMaxParticipants = 16;    // DdsConfig::max_participants_per_peer
constexpr int kDepth = 16;              // Qos::command().depth
constexpr int kDepthBestEffort = 4;     // Qos::sensor_stream().depth

int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

struct Options {
  std::string role;
  int domain = 0;
  std::string channel;
  int size = 1024;
  int count = 1000;
  int warmup = 10;
  double rate_hz = 0;  // 0 = back to back
  double reply_timeout_s = 1.0;
  double discovery_timeout_s = 10.0;
  bool handoff = false;
  bool shm = true;
  bool best_effort = false;  // BEST_EFFORT, keep-last 4 (= Qos::sensor_stream())
};

[[noreturn]] void usage(const char* msg) {
  std::fprintf(stderr,
               "%s\nusage: fast_native_pingpong ping|pong --domain D [--channel C] [--size B] "
               "[--count N] [--warmup W] [--rate HZ] [--reply-timeout S] [--discovery-timeout S] "
               "[--handoff] "
               "[--no-shm] [--best-effort]\n",
               msg);
  std::exit(2);
}

Options parse(int argc, char** argv) {
  if (argc < 2) usage("missing role");
  Options o;
  o.role = argv[1];
  if (o.role != "ping" && o.role != "pong") usage("role must be ping or pong");
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(("missing value after " + a).c_str());
      return argv[++i];
    };
    if (a == "--domain")
      o.domain = std::atoi(value().c_str());
    else if (a == "--channel")
      o.channel = value();
    else if (a == "--size")
      o.size = std::atoi(value().c_str());
    else if (a == "--count")
      o.count = std::atoi(value().c_str());
    else if (a == "--warmup")
      o.warmup = std::atoi(value().c_str());
    else if (a == "--rate")
      o.rate_hz = std::atof(value().c_str());
    else if (a == "--reply-timeout")
      o.reply_timeout_s = std::atof(value().c_str());
    else if (a == "--discovery-timeout")
      o.discovery_timeout_s = std::atof(value().c_str());
    else if (a == "--handoff")
      o.handoff = true;
    else if (a == "--no-shm")
      o.shm = false;
    else if (a == "--best-effort")
      o.best_effort = true;
    else
      usage(("unknown option " + a).c_str());
  }
  if (o.domain < 0 || o.domain > 232) usage("--domain must be 0..232");
  if (o.count < 1 || o.size < 0 || o.warmup < 0 || o.rate_hz < 0)
    usage("bad --count/--size/--warmup/--rate");
  return o;
}

std::string topic_name(const char* base, const std::string& channel) {
  return channel.empty() ? std::string(base) : std::string(base) + "/" + channel;
}

// The participant QoS of make_fast_backend() for the default DdsConfig.
fdds::DomainParticipantQos participant_qos(int domain, const std::string& name, bool shm) {
  fdds::DomainParticipantQos pq = fdds::PARTICIPANT_QOS_DEFAULT;
  pq.name(name);
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->sendBufferSize = kSocketBuffer;
  udp->receiveBufferSize = kSocketBuffer;
  udp->maxMessageSize = kMaxMessage;
  udp->interfaceWhiteList.push_back("127.0.0.1");
  pq.transport().use_builtin_transports = false;
  if (shm) {
    pq.transport().user_transports.push_back(
        std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  }
  pq.transport().user_transports.push_back(udp);
  pq.transport().send_socket_buffer_size = kSocketBuffer;
  pq.transport().listen_socket_buffer_size = kSocketBuffer;

  auto& builtin = pq.wire_protocol().builtin;
  for (int i = 0; i < kMaxParticipants; ++i) {
    frtps::Locator_t peer;
    peer.kind = LOCATOR_KIND_UDPv4;
    frtps::IPLocator::setIPv4(peer, "127.0.0.1");
    peer.port = static_cast<uint32_t>(7400 + 250 * domain + 10 + 2 * i);  // metatraffic unicast
    builtin.initialPeersList.push_back(peer);
  }
  frtps::Locator_t any;  // port 0: this participant's well-known unicast port; no multicast
  any.kind = LOCATOR_KIND_UDPv4;
  any.port = 0;
  builtin.metatrafficUnicastLocatorList.push_back(any);
  pq.wire_protocol().default_unicast_locator_list.push_back(any);
  return pq;
}

fdds::DataWriterQos writer_qos(bool best_effort) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind =
      best_effort ? fdds::BEST_EFFORT_RELIABILITY_QOS : fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = best_effort ? kDepthBestEffort : kDepth;
  q.endpoint().history_memory_policy = frtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  q.data_sharing().off();
  q.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  return q;
}

fdds::DataReaderQos reader_qos(bool best_effort) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind =
      best_effort ? fdds::BEST_EFFORT_RELIABILITY_QOS : fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = best_effort ? kDepthBestEffort : kDepth;
  q.endpoint().history_memory_policy = frtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  q.data_sharing().off();
  return q;
}

// Wakes the application thread (the --handoff mode, and the ping's wait for its reply).
struct Wakeup {
  std::mutex m;
  std::condition_variable cv;
  bool pending = false;
  void notify() {
    {
      std::lock_guard<std::mutex> l(m);
      pending = true;
    }
    cv.notify_one();
  }
  // false on timeout
  bool wait_until(int64_t deadline_ns) {
    std::unique_lock<std::mutex> l(m);
    while (!pending) {
      const int64_t left = deadline_ns - mono_ns();
      if (left <= 0) return false;
      cv.wait_for(l, std::chrono::nanoseconds(left));
    }
    pending = false;
    return true;
  }
};

// One participant with a writer on `out` and a reader on `in`, both Probe.
struct Endpoints {
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  fdds::DataWriter* writer = nullptr;
  fdds::DataReader* reader = nullptr;

  bool create(const Options& o, const std::string& name, const std::string& out,
              const std::string& in, fdds::DataReaderListener* listener) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    participant = factory->create_participant(static_cast<fdds::DomainId_t>(o.domain),
                                              participant_qos(o.domain, name, o.shm));
    if (participant == nullptr) return false;
    fdds::TypeSupport type(new mimic::msg::ProbePubSubType());
    if (type.register_type(participant) != RC::RETCODE_OK) return false;
    fdds::Topic* t_out =
        participant->create_topic(out, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Topic* t_in =
        participant->create_topic(in, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (t_out == nullptr || t_in == nullptr || publisher == nullptr || subscriber == nullptr)
      return false;
    writer = publisher->create_datawriter(t_out, writer_qos(o.best_effort));
    reader = subscriber->create_datareader(t_in, reader_qos(o.best_effort), listener,
                                           fdds::StatusMask::data_available());
    return writer != nullptr && reader != nullptr;
  }
  void destroy() {
    if (participant == nullptr) return;
    if (reader != nullptr) reader->set_listener(nullptr);
    participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
    participant = nullptr;
  }
  bool wait_matched(double timeout_s) const {
    const int64_t deadline = mono_ns() + static_cast<int64_t>(timeout_s * 1e9);
    for (;;) {
      fdds::PublicationMatchedStatus ws;
      fdds::SubscriptionMatchedStatus rs;
      writer->get_publication_matched_status(ws);
      reader->get_subscription_matched_status(rs);
      if (ws.current_count > 0 && rs.current_count > 0) return true;
      if (mono_ns() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
};

// ---- pong -------------------------------------------------------------------------------------
class PongListener : public fdds::DataReaderListener {
 public:
  PongListener(bool handoff, Wakeup& wake) : handoff_(handoff), wake_(wake) {}
  void on_data_available(fdds::DataReader* r) override {
    if (handoff_) {
      wake_.notify();
      return;
    }
    echo_all(r);
  }
  // Takes every queued probe and writes it back unchanged.
  void echo_all(fdds::DataReader* r) {
    fdds::SampleInfo info;
    while (r->take_next_sample(&sample_, &info) == RC::RETCODE_OK) {
      if (info.valid_data) {
        writer->write(&sample_);
        ++answered;
      }
    }
  }
  fdds::DataWriter* writer = nullptr;
  std::atomic<uint64_t> answered{0};

 private:
  bool handoff_;
  Wakeup& wake_;
  mimic::msg::Probe sample_;  // reused: no per-sample allocation of the payload
};

int run_pong(const Options& o, sigset_t& stop_signals) {
  Wakeup wake;
  PongListener listener(o.handoff, wake);
  Endpoints ep;
  if (!ep.create(o, "native_pong", topic_name("mimic/probe/pong", o.channel),
                 topic_name("mimic/probe/ping", o.channel), &listener)) {
    std::fprintf(stderr, "fast_native_pingpong pong: cannot create DDS entities\n");
    ep.destroy();
    return 3;
  }
  listener.writer = ep.writer;
  std::atomic<bool> stop{false};
  std::thread app;
  if (o.handoff) {
    app = std::thread([&] {
      while (!stop.load()) {
        if (wake.wait_until(mono_ns() + 100'000'000)) listener.echo_all(ep.reader);
      }
    });
  }
  int sig = 0;
  sigwait(&stop_signals, &sig);  // SIGINT / SIGTERM
  stop = true;
  if (app.joinable()) app.join();
  ep.reader->set_listener(nullptr);
  std::fprintf(stderr, "fast_native_pingpong pong: answered %llu\n",
               static_cast<unsigned long long>(listener.answered.load()));
  ep.destroy();
  return 0;
}

// ---- ping -------------------------------------------------------------------------------------
class PingListener : public fdds::DataReaderListener {
 public:
  PingListener(bool handoff, const std::string& origin) : handoff_(handoff), origin_(origin) {}
  void on_data_available(fdds::DataReader* r) override {
    if (handoff_) {
      wake.notify();
      return;
    }
    if (take_reply(r)) wake.notify();
  }
  // Takes everything queued; true (and stamps reply_ns) when the awaited reply was among it.
  bool take_reply(fdds::DataReader* r) {
    bool got = false;
    fdds::SampleInfo info;
    while (r->take_next_sample(&sample_, &info) == RC::RETCODE_OK) {
      if (info.valid_data && sample_.id() == expected.load() && sample_.origin() == origin_) {
        reply_ns.store(mono_ns());
        got = true;
      }
    }
    if (got) answered.store(true);
    return got;
  }
  Wakeup wake;
  std::atomic<uint64_t> expected{UINT64_MAX};
  std::atomic<int64_t> reply_ns{0};
  std::atomic<bool> answered{false};

 private:
  bool handoff_;
  std::string origin_;
  mimic::msg::Probe sample_;
};

double pct(std::vector<double> v, double p) {  // same estimator as `mimic ping`
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i =
      std::min(v.size() - 1, static_cast<size_t>(p / 100.0 * static_cast<double>(v.size())));
  return v[i];
}

int run_ping(const Options& o) {
  const std::string origin = "native_ping_" + std::to_string(getpid());
  PingListener listener(o.handoff, origin);
  Endpoints ep;
  if (!ep.create(o, "native_ping", topic_name("mimic/probe/ping", o.channel),
                 topic_name("mimic/probe/pong", o.channel), &listener)) {
    std::fprintf(stderr, "fast_native_pingpong ping: cannot create DDS entities\n");
    ep.destroy();
    return 3;
  }
  if (!ep.wait_matched(o.discovery_timeout_s)) {
    std::fprintf(stderr, "fast_native_pingpong ping: no pong within %.1f s\n",
                 o.discovery_timeout_s);
    ep.destroy();
    return 3;
  }
  mimic::msg::Probe p;
  p.origin(origin);
  p.payload().assign(static_cast<size_t>(o.size), 0xA5);
  std::vector<double> rtt_us;
  rtt_us.reserve(static_cast<size_t>(o.count));
  uint64_t lost = 0;
  const int total = o.warmup + o.count;
  // --rate: probes leave on a fixed schedule (like `mimic ping --set rate_hz`), else back to back
  const int64_t period_ns = o.rate_hz > 0 ? static_cast<int64_t>(1e9 / o.rate_hz) : 0;
  int64_t next_send = mono_ns();
  for (int i = 0; i < total; ++i) {
    if (period_ns > 0) {
      const timespec ts{static_cast<time_t>(next_send / 1'000'000'000),
                        static_cast<long>(next_send % 1'000'000'000)};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
      next_send = std::max(next_send + period_ns, mono_ns());
    }
    const uint64_t id = static_cast<uint64_t>(i);
    listener.answered.store(false);
    listener.expected.store(id);
    p.id(id);
    const int64_t sent = mono_ns();
    p.origin_stamp_ns(sent);
    ep.writer->write(&p);
    const int64_t deadline = sent + static_cast<int64_t>(o.reply_timeout_s * 1e9);
    bool got = false;
    while (!got && mono_ns() < deadline) {
      if (!listener.wake.wait_until(deadline)) break;
      if (o.handoff) {
        got = listener.take_reply(ep.reader);
      } else {
        got = listener.answered.load();
      }
    }
    if (i < o.warmup) continue;
    if (got) {
      rtt_us.push_back(static_cast<double>(listener.reply_ns.load() - sent) / 1e3);
    } else {
      ++lost;
    }
  }
  const double mn = rtt_us.empty() ? 0 : *std::min_element(rtt_us.begin(), rtt_us.end());
  const double mx = rtt_us.empty() ? 0 : *std::max_element(rtt_us.begin(), rtt_us.end());
  std::printf(
      "probes %d payload %d B: received %zu lost %llu | round trip us: min %.1f p50 %.1f p90 %.1f "
      "p99 "
      "%.1f max %.1f\n",
      o.count, o.size, rtt_us.size(), static_cast<unsigned long long>(lost), mn, pct(rtt_us, 50),
      pct(rtt_us, 90), pct(rtt_us, 99), mx);
  std::fflush(stdout);
  ep.reader->set_listener(nullptr);
  ep.destroy();
  return rtt_us.empty() ? 4 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  if (o.role == "ping") return run_ping(o);
  // The pong runs until SIGINT/SIGTERM. Block them before any middleware thread exists, so only
  // sigwait() sees them and the participant is always deleted cleanly (no stale SHM segments).
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  return run_pong(o, stop_signals);
}
