#pragma once
// headset_gateway: publishes the operator's head orientation (and position, when tracked) on
// "operator/headset" from an OpenHMD headset or from a UDP stream of pose datagrams.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mimic/core/runtime.hpp"
#include "mimic/core/source_filter.hpp"
#include "mimic/core/ticker.hpp"
#include "mimic/headset_gateway/openhmd_headset.hpp"
#include "mimic/headset_gateway/pose_stream.hpp"
#include "mimic/headset_gateway/udp_receiver.hpp"
#include "mimic/msg/all.hpp"

namespace mimic::headset_gateway {

struct OpenHmdConfig {
  std::string device;
  int device_index = -1;
  double frozen_timeout_s = 2.0;
  template <class V>
  void visit(V& v) {
    v("device", device,
      "product name (case-insensitive substring) of the OpenHMD device; \"\" = first real headset; "
      "\"HMD Null Device\" = OpenHMD's simulated headset");
    v("device_index", device_index, "OpenHMD list index to open (-1 = select by device)",
      config::Range{-1, 255});
    v("frozen_timeout_s", frozen_timeout_s,
      "a real device whose pose is bit-identical this long is reported stale (0 = never)",
      config::Range{0, 600});
  }
};

struct UdpConfig {
  std::string bind_address = "127.0.0.1";
  int port = 9770;
  double unit_tolerance = 0.01;
  std::string stamp = "receive";
  std::vector<std::string> allowed_sources;
  template <class V>
  void visit(V& v) {
    v("bind_address", bind_address, "IPv4 address to receive on (0.0.0.0 = every interface)");
    v("port", port, "UDP port (0 = ephemeral; the bound port is the health counter udp_port)",
      config::Range{0, 65535});
    v("unit_tolerance", unit_tolerance,
      "quaternions with |norm - 1| up to this are normalised, further off they are dropped",
      config::Range{0, 0.5});
    v("stamp", stamp,
      "source stamp: receive (time of arrival) | sender (packet timestamp; needs synchronised "
      "clocks)",
      config::OneOf{{"receive", "sender"}});
    v("allowed_sources", allowed_sources,
      "senders accepted: IPv4 addresses or a.b.c.d/prefix blocks; empty = any");
  }
};

struct HeadsetGatewayConfig {
  std::string source = "openhmd";
  double rate_hz = 90;
  double stale_timeout_s = 0.5;
  std::string device_name;
  OpenHmdConfig openhmd;
  UdpConfig udp;
  template <class V>
  void visit(V& v) {
    v("source", source,
      "openhmd (a headset on this machine) | udp (pose datagrams, docs/devices.md)",
      config::OneOf{{"openhmd", "udp"}});
    v("rate_hz", rate_hz,
      "openhmd: polling and publishing rate; udp: the most samples published per second",
      config::Range{1, 1000});
    v("stale_timeout_s", stale_timeout_s, "udp: no valid datagram for this long = status STALE",
      config::Range{0.01, 60});
    v("device_name", device_name,
      "HeadsetPose.device (\"\" = the OpenHMD product, or udp:<sender address>)");
    v.section("openhmd", openhmd, "source openhmd");
    v.section("udp", udp, "source udp");
  }
};

class HeadsetGatewayNode {
 public:
  static constexpr const char* kName = "headset_gateway";
  static constexpr const char* kDescription =
      "headset_gateway: publishes the operator's head pose on operator/headset from OpenHMD or "
      "a UDP pose stream (docs/devices.md).";
  using Config = HeadsetGatewayConfig;

  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context& ctx);

 private:
  StepResult step_openhmd(Context& ctx);
  StepResult step_udp(Context& ctx);
  void drain_udp();
  void publish(const HeadSample& s);
  void report(Context& ctx, bool force);

  Config cfg_;
  int64_t period_ns_ = 0;
  std::unique_ptr<dds::Writer<msg::HeadsetPose>> out_;
  msg::HeadsetPose msg_;
  uint64_t published_ = 0;
  int64_t next_report_ns_ = 0;

  // openhmd
  std::unique_ptr<OpenHmdHeadset> headset_;
  std::optional<FrozenDetector> frozen_;
  bool was_frozen_ = false;
  uint64_t frozen_events_ = 0;
  uint64_t read_errors_ = 0;
  Ticker tick_;  // rate_hz (OpenHMD polling)

  // udp
  std::optional<UdpReceiver> udp_;
  std::optional<PoseStream> stream_;
  SourceFilter allowed_sources_;
  std::vector<uint8_t> buffer_;
  std::optional<HeadSample> pending_;
  int64_t next_publish_ns_ = 0;
  uint32_t last_source_be_ = 0;
};

}  // namespace mimic::headset_gateway
