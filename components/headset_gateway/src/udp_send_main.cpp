// headset_udp_send: sends headset pose datagrams (packet.hpp) to a headset_gateway, for checking
// a deployment end to end without a headset and as a reference sender for headset apps.
//
//   headset_udp_send [--host 127.0.0.1] [--port 9770] [--rate-hz 90] [--count 0]
//                    [--yaw-deg 0] [--pitch-deg 0] [--roll-deg 0] [--yaw-rate-dps 0]
//                    [--frame operator|openxr|unity] [--position X,Y,Z] [--start-seq N]
//
// The pose is given in the operator frame (yaw left, pitch up, roll right-ear-down positive) and
// sent in --frame, so the gateway's conversion back to the operator frame is exercised.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "mimic/core/clock.hpp"
#include "mimic/core/ticker.hpp"
#include "mimic/headset_gateway/packet.hpp"

namespace {

using namespace mimic::headset_gateway;

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

int usage(const char* why) {
  if (why != nullptr) std::fprintf(stderr, "headset_udp_send: %s\n", why);
  std::fprintf(
      stderr,
      "usage: headset_udp_send [--host IP] [--port N] [--rate-hz HZ] [--count N (0 = forever)]\n"
      "         [--yaw-deg D] [--pitch-deg D] [--roll-deg D] [--yaw-rate-dps D]\n"
      "         [--frame operator|openxr|unity] [--position X,Y,Z] [--start-seq N (default: from "
      "the clock)]\n");
  return 2;
}

bool parse_double(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0' && std::isfinite(out);
}

}  // namespace

int main(int argc, char** argv) {
  std::string host = "127.0.0.1";
  double port = 9770, rate_hz = 90, count = 0, yaw = 0, pitch = 0, roll = 0, yaw_rate = 0;
  // A restarted sender should not look like a late packet: start from a clock-derived number.
  double start_seq = static_cast<double>(static_cast<uint32_t>(mimic::wall_now_ns() / 1000));
  SourceFrame frame = SourceFrame::operator_;
  bool has_position = false;
  double pos[3] = {0, 0, 0};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") return usage(nullptr), 0;
    if (i + 1 >= argc) return usage(("missing value for " + a).c_str());
    const char* v = argv[++i];
    bool ok = true;
    if (a == "--host")
      host = v;
    else if (a == "--port")
      ok = parse_double(v, port) && port >= 1 && port <= 65535;
    else if (a == "--rate-hz")
      ok = parse_double(v, rate_hz) && rate_hz > 0 && rate_hz <= 10000;
    else if (a == "--count")
      ok = parse_double(v, count) && count >= 0;
    else if (a == "--yaw-deg")
      ok = parse_double(v, yaw);
    else if (a == "--pitch-deg")
      ok = parse_double(v, pitch);
    else if (a == "--roll-deg")
      ok = parse_double(v, roll);
    else if (a == "--yaw-rate-dps")
      ok = parse_double(v, yaw_rate);
    else if (a == "--start-seq")
      ok = parse_double(v, start_seq) && start_seq >= 0 && start_seq <= 4294967295.0;
    else if (a == "--frame") {
      const std::string f = v;
      if (f == "operator")
        frame = SourceFrame::operator_;
      else if (f == "openxr")
        frame = SourceFrame::openxr;
      else if (f == "unity")
        frame = SourceFrame::unity;
      else
        ok = false;
    } else if (a == "--position") {
      has_position = std::sscanf(v, "%lf,%lf,%lf", &pos[0], &pos[1], &pos[2]) == 3;
      ok = has_position;
    } else {
      return usage(("unknown option " + a).c_str());
    }
    if (!ok) return usage(("bad value for " + a + ": " + v).c_str());
  }

  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(port));
  if (inet_pton(AF_INET, host.c_str(), &to.sin_addr) != 1)
    return usage("--host must be an IPv4 address");
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    std::perror("socket");
    return 3;
  }

  mimic::Ticker tick(mimic::seconds_to_ns(1.0 / rate_hz));
  tick.start();
  Packet p;
  p.frame = frame;
  p.has_position = has_position;
  const Vec3 pos_op{pos[0], pos[1], pos[2]};
  const Vec3 pos_frame = from_operator(pos_op, frame);
  p.position_xyz = {static_cast<float>(pos_frame.x), static_cast<float>(pos_frame.y),
                    static_cast<float>(pos_frame.z)};
  uint64_t sent = 0;
  for (uint64_t i = 0; count == 0 || i < static_cast<uint64_t>(count); ++i) {
    while (!tick.wait()) {
    }
    const double t = static_cast<double>(i) / rate_hz;
    // operator frame: yaw about z (left +), pitch about y (up = -y), roll about x (right ear down
    // +)
    const Quat q_op = multiply(multiply(axis_angle(0, 0, 1, (yaw + yaw_rate * t) * kDegToRad),
                                        axis_angle(0, 1, 0, -pitch * kDegToRad)),
                               axis_angle(1, 0, 0, roll * kDegToRad));
    const Quat q = from_operator(q_op, frame);
    p.orientation_wxyz = {static_cast<float>(q.w), static_cast<float>(q.x), static_cast<float>(q.y),
                          static_cast<float>(q.z)};
    p.sequence = static_cast<uint32_t>(static_cast<uint64_t>(start_seq) + i);
    p.timestamp_ns = mimic::wall_now_ns();
    const auto bytes = encode_packet(p);
    if (sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to),
               sizeof to) == static_cast<ssize_t>(bytes.size())) {
      ++sent;
    }
  }
  close(fd);
  std::fprintf(stderr, "headset_udp_send: sent %llu datagrams to %s:%d\n",
               static_cast<unsigned long long>(sent), host.c_str(), static_cast<int>(port));
  return 0;
}
