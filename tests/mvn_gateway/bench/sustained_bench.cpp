// mvn_sustained_bench: the real processes at a sustained MVN rate on loopback.
//   mimic_replay (CMU 01_01 as MVN datagrams, speed S: 120 Hz x S) -> UDP -> mvn_gateway ->
//   operator/body_pose -> a probe in this process.
// Counts what was sent (replay health), what the gateway received, published and dropped, and what
// the probe received, and measures latencies from the BodyPose stamps:
//   gateway  = publish_stamp - source_stamp (kernel receive of the datagram -> DDS write)
//   delivery = probe receipt - source_stamp  (kernel receive -> the probe holds the sample)
// Prints the figures; never judges them (exit 0 when the run completed).
//
//   mvn_sustained_bench [--speed 2] [--frames 2752] [--vendor fast|cyclone] [--split N]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "mvn_test_support.hpp"

namespace {
using namespace mimic;
using mvn_test::counter;
using mvn_test::counter_or;
using std::chrono::milliseconds;

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p / 100.0 * static_cast<double>(v.size())))];
}
}  // namespace

int main(int argc, char** argv) {
  double speed = 2.0;
  int frames = 2752;
  std::string vendor = "fast";
  int split = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--speed")
      speed = std::atof(argv[i + 1]);
    else if (k == "--frames")
      frames = std::atoi(argv[i + 1]);
    else if (k == "--vendor")
      vendor = argv[i + 1];
    else if (k == "--split")
      split = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr,
                   "usage: mvn_sustained_bench [--speed S] [--frames N] [--vendor fast|cyclone] "
                   "[--split N]\n");
      return 2;
    }
  }
  frames = std::clamp(frames, 2, 2752);
  split = std::clamp(split, 1, 23);
  const int domain = test::domain_for(1);
  setenv("MIMIC_DDS", vendor.c_str(), 1);
  mvn_test::Probe probe(domain);
  if (!probe.ok()) return 3;
  auto body = probe.participant->reader<msg::BodyPose>(
      "operator/body_pose",
      dds::Qos{"bench", dds::Qos::Reliability::best_effort, dds::Qos::Durability::volatile_, 8192});
  const std::string gw_name = "bench_gw_" + std::to_string(getpid());
  test::Process gw(mvn_test::node_args(
      MVN_GATEWAY_EXE, domain, gw_name,
      {"--set", "bind_address=127.0.0.1", "--set", "port=0", "--set", "stale_timeout_s=5"}));
  auto h = probe.wait_health(
      gw_name, [](const msg::Health& m) { return counter(m, "port").has_value(); },
      milliseconds(20000));
  if (!h) {
    std::fprintf(stderr, "gateway did not start\n");
    return 3;
  }
  const auto port = counter_or(*h, "port");
  const int64_t match_deadline = mono_now_ns() + 10'000'000'000LL;
  while (body->matched_writers() == 0 && mono_now_ns() < match_deadline)
    std::this_thread::sleep_for(milliseconds(5));

  const size_t max_bytes =
      split == 1 ? 1472 : 24 + 32 * static_cast<size_t>((23 + split - 1) / split);
  const std::string replay_name = "bench_replay_" + std::to_string(getpid());
  test::Process replay(mvn_test::node_args(
      MVN_REPLAY_EXE, domain, replay_name,
      {"--set", "destination_port=" + std::to_string(port), "--set",
       "end_frame=" + std::to_string(frames - 1), "--set", "speed=" + std::to_string(speed),
       "--set", "max_datagram_bytes=" + std::to_string(max_bytes)}));
  std::vector<double> gw_us, delivery_us;
  std::vector<uint32_t> counters_seen;
  gw_us.reserve(static_cast<size_t>(frames));
  delivery_us.reserve(static_cast<size_t>(frames));
  const int64_t t0 = mono_now_ns();
  auto take = [&] {
    if (!body->wait(milliseconds(20))) return;
    for (auto& m : body->take_all()) {
      const int64_t now = wall_now_ns();
      gw_us.push_back(
          static_cast<double>(m.header().publish_stamp_ns() - m.header().source_stamp_ns()) / 1e3);
      delivery_us.push_back(static_cast<double>(now - m.header().source_stamp_ns()) / 1e3);
      counters_seen.push_back(m.sample_counter());
    }
  };
  std::optional<int> replay_code;
  const int64_t deadline = t0 + static_cast<int64_t>((frames / (120.0 * speed) + 30) * 1e9);
  while (!replay_code && mono_now_ns() < deadline) {
    take();
    replay_code = replay.wait(milliseconds(0));
  }
  const double run_s = static_cast<double>(mono_now_ns() - t0) / 1e9;
  const int64_t tail = mono_now_ns() + 3'000'000'000LL;
  while (counters_seen.size() < static_cast<size_t>(frames) && mono_now_ns() < tail) take();
  auto rh = probe.wait_health(
      replay_name, [](const msg::Health& m) { return m.state() == msg::LIFECYCLE_FINALIZED; },
      milliseconds(2000));
  if (!rh) rh = probe.latest(replay_name);
  auto gh = probe.wait_health(
      gw_name,
      [&](const msg::Health& m) {
        return counter_or(m, "published", 0) >= static_cast<uint64_t>(frames);
      },
      milliseconds(2000));
  if (!gh) gh = probe.latest(gw_name);
  uint64_t continuity_breaks = 0;
  for (size_t i = 1; i < counters_seen.size(); ++i)
    continuity_breaks += counters_seen[i] != counters_seen[i - 1] + 1;

  std::printf(
      "mvn_sustained_bench: %d frames at %.0f Hz (speed %.2f), %d datagram(s)/sample, %s DDS, run "
      "%.2f s, replay exit %d\n",
      frames, 120.0 * speed, speed, split, vendor.c_str(), run_s, replay_code.value_or(-1));
  const bool final_health = rh && rh->state() == msg::LIFECYCLE_FINALIZED;
  std::printf("  replay   sent datagrams %llu%s  send errors %llu  max lateness %.2f ms\n",
              static_cast<unsigned long long>(rh ? counter_or(*rh, "datagrams_sent", 0) : 0),
              final_health ? "" : " (its last health before exit)",
              static_cast<unsigned long long>(rh ? counter_or(*rh, "send_errors", 0) : 0),
              rh ? static_cast<double>(counter_or(*rh, "max_lateness_us", 0)) / 1e3 : 0.0);
  if (gh) {
    std::printf(
        "  gateway  datagrams %llu  samples %llu  published %llu  dropped %llu  gaps %llu  "
        "out_of_order %llu\n",
        static_cast<unsigned long long>(counter_or(*gh, "datagrams", 0)),
        static_cast<unsigned long long>(counter_or(*gh, "samples", 0)),
        static_cast<unsigned long long>(counter_or(*gh, "published", 0)),
        static_cast<unsigned long long>(counter_or(*gh, "dropped", 0)),
        static_cast<unsigned long long>(counter_or(*gh, "gaps", 0)),
        static_cast<unsigned long long>(counter_or(*gh, "out_of_order", 0)));
  }
  std::printf(
      "  probe    received %zu of %d (lost %lld)  counter continuity breaks %llu  DDS gaps %llu\n",
      counters_seen.size(), frames,
      static_cast<long long>(frames) - static_cast<long long>(counters_seen.size()),
      static_cast<unsigned long long>(continuity_breaks),
      static_cast<unsigned long long>(body->gaps()));
  std::printf(
      "  latency us  gateway (kernel rx -> write): p50 %.1f p99 %.1f max %.1f | delivery (kernel "
      "rx -> probe): p50 %.1f p99 %.1f max %.1f\n",
      pct(gw_us, 50), pct(gw_us, 99),
      gw_us.empty() ? 0 : *std::max_element(gw_us.begin(), gw_us.end()), pct(delivery_us, 50),
      pct(delivery_us, 99),
      delivery_us.empty() ? 0 : *std::max_element(delivery_us.begin(), delivery_us.end()));
  std::fflush(stdout);
  gw.signal(SIGTERM);
  gw.wait(milliseconds(2000));
  return replay_code == 0 ? 0 : 1;
}
