// facade_stream: a one-way sender / receiver over the mimic facade, for the delivery benchmark
// (e.g. 300 KB samples at 30 Hz for 10 s, QoS "command" = reliable).
//
// Unlike `mimic ping` (one outstanding probe, the next one waits for the reply) the sender here
// keeps its rate whatever the receiver does, which is what a camera or a command stream does. The
// receiver counts which of the sequence numbers 1..N (header.seq, set by the facade) arrived.
//
//   facade_stream recv --vendor fast|cyclone --domain D [--channel C] [--qos Q] --count N
//                      [--idle-timeout S] [--discovery-timeout S]
//   facade_stream send --vendor fast|cyclone --domain D [--channel C] [--qos Q] --count N
//                      [--rate HZ] [--size B] [--discovery-timeout S] [--settle S]
//   either: [--security DIR --identity NAME]   DDS-Security with a `mimic security init` directory
//
// Start the receiver first. The receiver prints
//   stream recv: expected N received R (P %) lost L dup_or_old O | one-way us: p50 .. p99 .. max ..
// (one-way = receipt wall clock - header.publish_stamp_ns; both ends on one host, one clock).
// The sender prints what it wrote and how long write() took. Neither judges the figures.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "mimic/core/clock.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"

namespace {

using mimic::mono_now_ns;
using mimic::wall_now_ns;

struct Options {
  std::string role;
  std::string vendor = "fast";
  int domain = 0;
  std::string channel;
  std::string qos = "command";
  int count = 300;
  double rate_hz = 30;
  int size = 307200;
  double idle_timeout_s = 3;
  double discovery_timeout_s = 15;
  double settle_s = 0.5;
  std::string security_dir, identity;
};

[[noreturn]] void usage(const std::string& msg) {
  std::fprintf(stderr,
               "%s\nusage: facade_stream send|recv --vendor fast|cyclone --domain D [--channel C] "
               "[--qos Q] [--count N] [--rate HZ] [--size B] [--idle-timeout S] "
               "[--discovery-timeout S] [--settle S] [--security DIR --identity NAME]\n",
               msg.c_str());
  std::exit(2);
}

Options parse(int argc, char** argv) {
  if (argc < 2) usage("missing role");
  Options o;
  o.role = argv[1];
  if (o.role != "send" && o.role != "recv") usage("role must be send or recv");
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage("missing value after " + a);
      return argv[++i];
    };
    if (a == "--vendor")
      o.vendor = value();
    else if (a == "--domain")
      o.domain = std::atoi(value().c_str());
    else if (a == "--channel")
      o.channel = value();
    else if (a == "--qos")
      o.qos = value();
    else if (a == "--count")
      o.count = std::atoi(value().c_str());
    else if (a == "--rate")
      o.rate_hz = std::atof(value().c_str());
    else if (a == "--size")
      o.size = std::atoi(value().c_str());
    else if (a == "--idle-timeout")
      o.idle_timeout_s = std::atof(value().c_str());
    else if (a == "--discovery-timeout")
      o.discovery_timeout_s = std::atof(value().c_str());
    else if (a == "--settle")
      o.settle_s = std::atof(value().c_str());
    else if (a == "--security")
      o.security_dir = value();
    else if (a == "--identity")
      o.identity = value();
    else
      usage("unknown option " + a);
  }
  if (o.count < 1 || o.size < 0 || o.rate_hz <= 0) usage("bad --count/--size/--rate");
  return o;
}

double pct(std::vector<double> v, double p) {  // same estimator as `mimic ping`
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i =
      std::min(v.size() - 1, static_cast<size_t>(p / 100.0 * static_cast<double>(v.size())));
  return v[i];
}

std::shared_ptr<mimic::dds::Participant> participant(const Options& o, const std::string& name) {
  mimic::dds::DdsConfig cfg;  // defaults: loopback only, no multicast, peers 127.0.0.1
  cfg.vendor = o.vendor;
  cfg.domain_id = o.domain;
  if (!o.security_dir.empty()) {
    cfg.security.enabled = true;
    cfg.security.directory = o.security_dir;
    cfg.security.identity = o.identity;
  }
  auto p = mimic::dds::Participant::create(cfg, name);
  if (!p) {
    std::fprintf(stderr, "facade_stream: %s\n", p.error().message.c_str());
    std::exit(3);
  }
  return *p;
}

mimic::dds::Qos qos_of(const std::string& name) {
  auto q = mimic::dds::Qos::by_name(name);
  if (!q) usage(q.error().message);
  return *q;
}

std::string topic(const Options& o) {
  return o.channel.empty() ? std::string("mimic/probe/stream") : "mimic/probe/stream/" + o.channel;
}

int run_recv(const Options& o) {
  auto p = participant(o, "bench_stream_recv");
  auto reader = p->reader<mimic::msg::Probe>(topic(o), qos_of(o.qos));
  const int64_t disc_deadline = mono_now_ns() + static_cast<int64_t>(o.discovery_timeout_s * 1e9);
  while (reader->matched_writers() == 0) {
    if (mono_now_ns() > disc_deadline) {
      std::fprintf(stderr, "facade_stream recv: no sender within %.1f s\n", o.discovery_timeout_s);
      return 3;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::vector<char> seen(static_cast<size_t>(o.count) + 1, 0);
  std::vector<double> one_way_us;
  one_way_us.reserve(static_cast<size_t>(o.count));
  uint64_t received = 0, dup_or_old = 0, max_seq = 0;
  const int64_t idle_ns = static_cast<int64_t>(o.idle_timeout_s * 1e9);
  int64_t last_rx = mono_now_ns();
  bool first = false;
  mimic::msg::Probe s;
  while (max_seq < static_cast<uint64_t>(o.count)) {
    // Before the first sample allow the sender its start-up time; then stop after idle_timeout.
    const int64_t limit =
        first ? idle_ns : idle_ns + static_cast<int64_t>(o.discovery_timeout_s * 1e9);
    if (mono_now_ns() - last_rx > limit) break;
    if (!reader->wait(std::chrono::milliseconds(100))) continue;
    while (reader->take_next(s)) {
      const int64_t now_wall = wall_now_ns();
      last_rx = mono_now_ns();
      first = true;
      const uint64_t seq = s.header().seq();
      if (seq >= 1 && seq <= static_cast<uint64_t>(o.count) && seen[seq] == 0) {
        seen[seq] = 1;
        ++received;
        one_way_us.push_back(static_cast<double>(now_wall - s.header().publish_stamp_ns()) / 1e3);
      } else {
        ++dup_or_old;
      }
      max_seq = std::max(max_seq, seq);
    }
  }
  const double frac = 100.0 * static_cast<double>(received) / static_cast<double>(o.count);
  const double mx =
      one_way_us.empty() ? 0 : *std::max_element(one_way_us.begin(), one_way_us.end());
  std::printf(
      "stream recv: expected %d received %llu (%.1f %%) lost %llu dup_or_old %llu | one-way us: "
      "p50 %.1f p99 "
      "%.1f max %.1f\n",
      o.count, static_cast<unsigned long long>(received), frac,
      static_cast<unsigned long long>(static_cast<uint64_t>(o.count) - received),
      static_cast<unsigned long long>(dup_or_old), pct(one_way_us, 50), pct(one_way_us, 99), mx);
  // Which sequence numbers never arrived (first ranges only): tells start-up losses from
  // losses in mid-stream.
  std::string missing;
  int ranges = 0;
  for (int i = 1; i <= o.count && ranges < 8; ++i) {
    if (seen[static_cast<size_t>(i)] != 0) continue;
    int j = i;
    while (j + 1 <= o.count && seen[static_cast<size_t>(j + 1)] == 0) ++j;
    missing.append(" ").append(std::to_string(i));
    if (j > i) missing.append("-").append(std::to_string(j));
    ++ranges;
    i = j;
  }
  if (!missing.empty())
    std::printf("stream recv: missing seq%s%s\n", missing.c_str(), ranges == 8 ? " ..." : "");
  std::fflush(stdout);
  return 0;
}

int run_send(const Options& o) {
  auto p = participant(o, "bench_stream_send");
  auto writer = p->writer<mimic::msg::Probe>(topic(o), qos_of(o.qos));
  if (!writer->wait_for_readers(
          1, std::chrono::milliseconds(static_cast<int64_t>(o.discovery_timeout_s * 1000)))) {
    std::fprintf(stderr, "facade_stream send: no receiver within %.1f s\n", o.discovery_timeout_s);
    return 3;
  }
  // The writer has matched the reader; give the reader side time to match the writer as well.
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int64_t>(o.settle_s * 1000)));
  mimic::msg::Probe s;
  s.origin("bench_stream_send");
  s.payload().assign(static_cast<size_t>(o.size), 0x5A);
  std::vector<double> write_us;
  write_us.reserve(static_cast<size_t>(o.count));
  uint64_t failed = 0;
  const int64_t period = static_cast<int64_t>(1e9 / o.rate_hz);
  const int64_t start = mono_now_ns();
  int64_t next = start;
  for (int i = 0; i < o.count; ++i) {
    s.id(static_cast<uint64_t>(i));
    s.header().source_stamp_ns(wall_now_ns());
    const int64_t t0 = mono_now_ns();
    s.origin_stamp_ns(t0);
    if (!writer->write(s)) ++failed;
    write_us.push_back(static_cast<double>(mono_now_ns() - t0) / 1e3);
    next += period;
    const int64_t wait = next - mono_now_ns();
    if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
  }
  const double secs = static_cast<double>(mono_now_ns() - start) / 1e9;
  std::printf(
      "stream send: wrote %d samples of %d B in %.2f s (%.1f Hz), write() failed %llu | write() "
      "us: p50 %.1f p99 %.1f\n",
      o.count, o.size, secs, o.count / secs, static_cast<unsigned long long>(failed),
      pct(write_us, 50), pct(write_us, 99));
  std::fflush(stdout);
  // Keep the writer alive (reliable repairs) until the receiver has finished and left.
  const int64_t linger_deadline = mono_now_ns() + 10'000'000'000LL;
  while (writer->matched_readers() > 0 && mono_now_ns() < linger_deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    return o.role == "recv" ? run_recv(o) : run_send(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "facade_stream %s: %s\n", o.role.c_str(), e.what());
    return 3;
  }
}
