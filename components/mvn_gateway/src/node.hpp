#pragma once
// mvn_gateway: Xsens MVN network stream (UDP) -> mimic::msg::BodyPose on "operator/body_pose".
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "body.h"
#include "mimic/core/runtime.hpp"
#include "mimic/core/source_filter.hpp"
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
    std::vector<std::string> allowed_sources{"127.0.0.0/8"};
    std::string mvn_host;
    int max_sources = 4;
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
      v("allowed_sources", allowed_sources,
        "senders accepted: IPv4 addresses or a.b.c.d/prefix blocks (empty = any); others are "
        "dropped (dropped_source)");
      v("mvn_host", mvn_host,
        "IPv4 address of the PC running MVN, accepted besides allowed_sources (\"\" = none)");
      v("max_sources", max_sources,
        "senders tracked at once, each with its own sample counters; a character belongs to the "
        "sender that streams it until that one is stale (others: dropped_other_source)",
        config::Range{1, 64});
    }
  };

  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context& ctx);

 private:
  void handle(uint32_t source_be, const uint8_t* data, size_t size, int64_t wall_ns,
              int64_t mono_ns);
  Decoder* decoder_for(uint32_t source_be, int64_t mono_ns);
  DecoderCounters counters() const;
  void update_health(Context& ctx, int64_t mono_ns);

  Config cfg_;
  double position_scale_ = 1.0;
  DecoderConfig decoder_cfg_;
  SourceFilter allowed_;
  // one decoder per sender: a stream from one address never advances another's sample counters
  struct Source {
    Decoder decoder;
    int64_t last_mono_ns = 0;
  };
  std::map<uint32_t, Source> sources_;
  DecoderCounters retired_;  // counters of senders dropped from sources_
  struct Owner {
    uint32_t source_be = 0;
    int64_t last_mono_ns = 0;
  };
  std::map<uint8_t, Owner> owners_;  // character id -> the sender it is taken from
  std::optional<UdpSocket> socket_;
  std::unique_ptr<ReceiveBatch> batch_;
  std::unique_ptr<dds::Writer<msg::BodyPose>> writer_;
  msg::BodyPose out_;
  std::string endpoint_;
  int64_t active_since_mono_ns_ = 0;
  uint64_t published_ = 0;
  uint64_t filtered_ = 0;
  uint64_t dropped_source_ = 0;        // sender not in allowed_sources / mvn_host
  uint64_t dropped_other_source_ = 0;  // a character another live sender streams
  uint64_t dropped_too_many_sources_ = 0;
  uint64_t truncated_ = 0;
  uint64_t stale_events_ = 0;
  uint8_t status_ = 0;
  uint64_t drops_seen_ = 0;
  int64_t last_drop_mono_ns_ = 0;
};

}  // namespace mimic::mvn_gateway
