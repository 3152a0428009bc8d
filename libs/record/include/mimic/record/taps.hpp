#pragma once
// Type-erased readers of any mimic or ROS 2 topic ("taps"), found by DDS type name: each sample is
// handed on as its CDR payload (as a DDS writer put it on the wire), with the schema a recording
// or a Foxglove client needs to decode it. mimic_record records taps; the console serves them as
// Foxglove WebSocket channels.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mimic/core/dds.hpp"

namespace mimic::record {

// One subscribed topic, type erased.
class Tap {
 public:
  using Sink = std::function<void(const std::vector<uint8_t>& cdr, int64_t publish_stamp_ns)>;
  virtual ~Tap() = default;
  virtual size_t drain(const Sink& sink) = 0;  // takes every queued sample, oldest first
  virtual uint64_t gaps() const = 0;
  virtual uint64_t out_of_order() const = 0;
  virtual uint64_t malformed() const = 0;  // samples that did not deserialise as the topic's type
  virtual size_t matched() const = 0;
};

using TapFactory = std::unique_ptr<Tap> (*)(dds::Participant&, const std::string& topic,
                                            const dds::Qos&, std::function<void()> on_data);

// What is known of a DDS type: how to subscribe, and the schema of its channels.
struct TapType {
  TapFactory make;
  std::string schema_name;      // mimic::msg::<Type> / pkg/msg/Type
  std::string schema_encoding;  // omgidl / ros2msg
  const std::string* schema_data;
  bool ros2;  // a ROS 2 type (idl/ros2): schema as rosbag2 writes it
};

// By DDS type name: mimic's own messages (OMG IDL schema: every mimic message) and the ROS 2
// types (ros2msg: the .msg definition with its dependencies).
const std::map<std::string, TapType>& tap_types();

}  // namespace mimic::record
