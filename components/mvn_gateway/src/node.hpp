#pragma once
// mvn_gateway: Xsens MVN network stream (UDP) -> mimic::msg::BodyPose on "operator/body_pose".
#include <memory>
#include <optional>
#include <string>

#include "body.h"
#include "mimic/core/runtime.hpp"
#include "mimic/mvn_gateway/decoder.hpp"
#include "mimic/mvn_gateway/udp.hpp"

namespace mimic::mvn_gateway {

class MvnGatewayNode {
 public:
  static constexpr const char* kName = "mvn_gateway";
  static constexpr const char* kDescription =
      "mvn_gateway: receives the Xsens MVN network stream (UDP, quaternion datagrams) and "
      "publishes "
      "each character's body pose on operator/body_pose.";

  struct Config {
    std::string bind_address = "0.0.0.0";
    int port = kDefaultPort;
    int character_id = -1;
    double stale_timeout_s = 0.5;
    int receive_buffer_bytes = 1 << 20;
    std::string position_unit = "m";
    int max_character_id = 15;
    double reassembly_timeout_s = 0.25;
    double quaternion_norm_tolerance = 0.01;
    std::string topic = "operator/body_pose";
    template <class V>
    void visit(V& v) {
      v("bind_address", bind_address,
        "IPv4 address the UDP socket binds to (0.0.0.0 = every interface)");
      v("port", port,
        "UDP port of the MVN network streamer (0 = any free port, reported as counter 'port')",
        config::Range{0, 65535});
      v("character_id", character_id,
        "publish only this MVN character (avatar) id; -1 = every character",
        config::Range{-1, 255});
      v("stale_timeout_s", stale_timeout_s, "no pose sample for this long -> health STATUS_STALE",
        config::Range{0.01, 3600});
      v("receive_buffer_bytes", receive_buffer_bytes,
        "UDP receive buffer (SO_RCVBUF; capped by net.core.rmem_max)",
        config::Range{4096, 1 << 30});
      v("position_unit", position_unit,
        "unit of the streamed positions: m (what MVN sends in practice) or cm (the spec text)",
        config::OneOf{{"m", "cm"}});
      v("max_character_id", max_character_id,
        "datagrams of a character id above this are dropped (bad_character)",
        config::Range{0, 255});
      v("reassembly_timeout_s", reassembly_timeout_s,
        "a sample split over several datagrams must complete within this",
        config::Range{0.001, 10});
      v("quaternion_norm_tolerance", quaternion_norm_tolerance,
        "| |q| - 1 | above this drops the datagram (out_of_range)", config::Range{1e-6, 0.5});
      v("topic", topic, "output topic (BodyPose, QoS sensor_stream)");
    }
  };

  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context& ctx);

 private:
  void handle(const uint8_t* data, size_t size, int64_t wall_ns, int64_t mono_ns);
  void update_health(Context& ctx, int64_t mono_ns);

  Config cfg_;
  double position_scale_ = 1.0;
  std::optional<Decoder> decoder_;
  std::optional<UdpSocket> socket_;
  std::unique_ptr<ReceiveBatch> batch_;
  std::unique_ptr<dds::Writer<msg::BodyPose>> writer_;
  msg::BodyPose out_;
  std::string endpoint_;
  int64_t active_since_mono_ns_ = 0;
  uint64_t published_ = 0;
  uint64_t filtered_ = 0;
  uint64_t truncated_ = 0;
  uint64_t stale_events_ = 0;
  uint8_t status_ = 0;
  uint64_t drops_seen_ = 0;
  int64_t last_drop_mono_ns_ = 0;
};

}  // namespace mimic::mvn_gateway
