// Test helper: a member (or would-be member) of a secure deployment that commands the robot.
// Writes robot/joint_command (JointCommand, `robot` = <tag>) at 50 Hz until it is stopped, or with
// <tag> "estop" an e-stop engage on safety/estop. Prints "writer ready" once its writer exists; a
// participant or writer the files do not allow is exit 3 with the facade's reason.
//
//   security_secure_writer <vendor> <domain> <namespace> <security directory> <identity> <tag>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"

int main(int argc, char** argv) {
  using namespace mimic;
  if (argc != 7) {
    std::fprintf(stderr, "usage: %s vendor domain namespace directory identity tag\n", argv[0]);
    return 2;
  }
  dds::DdsConfig cfg;
  cfg.vendor = argv[1];
  cfg.domain_id = std::atoi(argv[2]);
  cfg.topic_namespace = argv[3];
  cfg.shared_memory = false;
  cfg.security.enabled = true;
  cfg.security.directory = argv[4];
  cfg.security.identity = argv[5];
  auto p = dds::Participant::create(cfg, argv[5]);
  if (!p) {
    std::fprintf(stderr, "%s\n", p.error().message.c_str());
    return 3;
  }
  const std::string tag = argv[6];
  std::unique_ptr<dds::Writer<msg::JointCommand>> w;
  std::unique_ptr<dds::Writer<msg::EStop>> estop;
  try {
    if (tag == "estop")
      estop = (*p)->writer<msg::EStop>("safety/estop", dds::Qos::event_latched());
    else
      w = (*p)->writer<msg::JointCommand>("robot/joint_command", dds::Qos::sensor_stream());
  } catch (const StartError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 3;
  }
  std::printf("writer ready\n");
  std::fflush(stdout);
  msg::JointCommand c;
  c.robot(tag);
  msg::EStop e;
  e.source(argv[5]);
  for (;;) {
    if (w) w->write(c);
    if (estop) estop->write(e);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}
