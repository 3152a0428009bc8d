// Test helper: a stand-in for the safety filter. Publishes robot/joint_command at a fixed rate
// (the profile's neutral posture with a sine on one joint, within its limits) until it is stopped
// or killed. Prints "writer ready" once the adapter's reader has matched.
//
//   robot_adapter_command_writer <vendor> <domain> <namespace> <robot> <joint> <amplitude>
//   [rate_hz]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "mimic/core/clock.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/robot_model/profile.hpp"

int main(int argc, char** argv) {
  using namespace mimic;
  if (argc < 7) {
    std::fprintf(stderr, "usage: %s vendor domain namespace robot joint amplitude [rate_hz]\n",
                 argv[0]);
    return 2;
  }
  auto profile = robot_model::RobotProfile::load_by_id(argv[4]);
  if (!profile) {
    std::fprintf(stderr, "%s\n", profile.error().message.c_str());
    return 2;
  }
  const auto joint = profile->index(argv[5]);
  if (!joint) return 2;
  const double amplitude = std::atof(argv[6]);
  const double rate = argc > 7 ? std::atof(argv[7]) : 100.0;
  dds::DdsConfig cfg;
  cfg.vendor = argv[1];
  cfg.domain_id = std::atoi(argv[2]);
  cfg.topic_namespace = argv[3];
  cfg.shared_memory = false;  // it is SIGKILLed by the test: leave nothing in /dev/shm
  auto p = dds::Participant::create(cfg, "command_writer");
  if (!p) {
    std::fprintf(stderr, "%s\n", p.error().message.c_str());
    return 3;
  }
  auto w = (*p)->writer<msg::JointCommand>("robot/joint_command", dds::Qos::sensor_stream());
  w->wait_for_readers(1, std::chrono::milliseconds(20000));
  std::printf("writer ready\n");
  std::fflush(stdout);
  msg::JointCommand c;
  c.robot(profile->id());
  c.names(profile->joint_names());
  const auto q0 = *profile->posture();
  const auto& ji = profile->joints()[*joint];
  const int64_t period = static_cast<int64_t>(1e9 / rate);
  const int64_t t0 = mono_now_ns();
  for (int64_t k = 0;; ++k) {
    auto q = q0;
    const double t = static_cast<double>(k) / rate;
    q[*joint] = ji.clamp(q0[*joint] + amplitude * std::sin(2.0 * M_PI * 0.5 * t));
    c.positions(q);
    c.header().source_stamp_ns(wall_now_ns());
    w->write(c);
    const int64_t next = t0 + (k + 1) * period;
    const int64_t now = mono_now_ns();
    if (next > now) std::this_thread::sleep_for(std::chrono::nanoseconds(next - now));
  }
}
