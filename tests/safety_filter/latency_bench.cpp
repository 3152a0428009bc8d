// Latency of the safety_filter process: a joint target written by a probe participant (stamped
// with its write time as source stamp) -> the joint command it produces, taken by the same probe
// (one host, one clock), while a fake robot publishes robot/joint_state at 100 Hz. Prints
// p50/p90/p99/max per vendor; never asserts on time.
//   safety_filter_latency_bench [samples=2000] [rate_hz=120]
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "domain.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/robot_model/profile.hpp"
#include "process.hpp"
#include "test_env.hpp"

using namespace mimic;

static int run(const std::string& vendor, int samples, double rate_hz) {
  const auto profile = robot_model::RobotProfile::load_by_id("nao_v5").value();
  dds::DdsConfig cfg;
  cfg.vendor = vendor;
  cfg.domain_id = test::domain_for();
  cfg.topic_namespace = "sflat" + std::to_string(getpid()) + vendor;
  auto participant = dds::Participant::create(cfg, "latency_probe").value();
  auto state_out =
      participant->writer<msg::JointState>("robot/joint_state", dds::Qos::sensor_stream());
  auto target_out =
      participant->writer<msg::JointTarget>("robot/joint_target", dds::Qos::sensor_stream());
  auto command_in =
      participant->reader<msg::JointCommand>("robot/joint_command", dds::Qos::sensor_stream());
  test::Process sut(test::node_args(SAFETY_FILTER_EXE, vendor, cfg.domain_id, cfg.topic_namespace,
                                    {"--set", "ramp.enabled=false", "--set", "log_level=warn"}),
                    {}, true);
  const auto names = profile.joint_names();
  std::vector<double> q = profile.posture("").value();
  std::atomic<bool> running{true};
  std::thread robot([&] {  // the robot reports where it is, 100 Hz
    msg::JointState s;
    s.robot("nao_v5");
    s.names(names);
    s.positions(q);
    while (running) {
      s.header().source_stamp_ns(wall_now_ns());
      state_out->write(s);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  if (!target_out->wait_for_readers(1, std::chrono::milliseconds(20000)) ||
      !command_in->wait(std::chrono::seconds(20))) {
    std::printf("%s: the safety filter did not start\n%s\n", vendor.c_str(), sut.output().c_str());
    running = false;
    robot.join();
    return 1;
  }
  msg::JointTarget t;
  t.robot("nao_v5");
  t.names(names);
  t.tracking_confidence(1.0f);
  t.persons_in_view(1);
  std::vector<double> lat_us;
  const int warmup = static_cast<int>(rate_hz);  // the start-up hold and filter warm-up
  const auto period = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / rate_hz));
  auto next = std::chrono::steady_clock::now();
  for (int k = 0; k < samples + warmup; ++k) {
    std::vector<double> p = profile.posture("").value();
    p[0] = 0.3 * std::sin(0.02 * k);
    t.positions(p);
    const int64_t stamp = wall_now_ns();
    t.header().source_stamp_ns(stamp);
    command_in->take_all();  // ticks in between are not this target's
    target_out->write(t);
    const int64_t deadline = mono_now_ns() + 50'000'000;
    bool got = false;
    while (!got && mono_now_ns() < deadline) {
      if (!command_in->wait(std::chrono::milliseconds(5))) continue;
      for (const auto& c : command_in->take_all()) {
        if (!got && c.header().source_stamp_ns() == stamp) {
          if (k >= warmup) lat_us.push_back(static_cast<double>(wall_now_ns() - stamp) * 1e-3);
          got = true;
        }
      }
    }
    next += period;
    std::this_thread::sleep_until(next);
  }
  running = false;
  robot.join();
  sut.signal(SIGTERM);
  sut.wait(std::chrono::milliseconds(3000));
  if (lat_us.empty()) {
    std::printf("%s: no command answered a target\n", vendor.c_str());
    return 1;
  }
  std::sort(lat_us.begin(), lat_us.end());
  auto pct = [&](double p) {
    return lat_us[std::min(lat_us.size() - 1,
                           static_cast<size_t>(p * static_cast<double>(lat_us.size())))];
  };
  std::printf(
      "safety_filter on %-7s target -> command, %zu/%d samples at %.0f Hz: p50 %.0f us, p90 %.0f "
      "us, "
      "p99 %.0f us, max %.0f us\n",
      vendor.c_str(), lat_us.size(), samples, rate_hz, pct(0.5), pct(0.9), pct(0.99),
      lat_us.back());
  return 0;
}

int main(int argc, char** argv) {
  const int samples = argc > 1 ? std::atoi(argv[1]) : 2000;
  const double rate = argc > 2 ? std::atof(argv[2]) : 120;
  int rc = 0;
  for (const char* v : {"fast", "cyclone"}) rc |= run(v, samples, rate);
  return rc;
}
