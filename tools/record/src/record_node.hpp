#pragma once
// mimic_record: subscribes to mimic topics and ROS 2 topics with their IDL types (found by
// discovery), writes every sample as its CDR payload into an MCAP file with the schema (mimic
// types: OMG IDL; ROS 2 types: the .msg definition, channels named as rosbag2 names them), and
// reports per-topic rates, bytes and sequence gaps (the introspection figures of a running system).
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mimic/core/runtime.hpp"
#include "mimic/core/wakeup.hpp"
#include "mimic/record/mcap.hpp"
#include "mimic/record/taps.hpp"

namespace mimic::record {

class RecordNode {
 public:
  static constexpr const char* kName = "mimic_record";
  static constexpr const char* kDescription =
      "mimic_record: records mimic and ROS 2 topics (CDR payloads + OMG IDL / ROS 2 .msg "
      "schemas) to an MCAP file that Foxglove and other MCAP tools open, and reports per-topic "
      "rates, bytes and gaps (drops).";

  struct Config {
    std::vector<std::string> topics;
    std::string output = "recording.mcap";
    double duration_s = 0;
    int max_messages = 0;
    double discovery_s = 1.0;
    int queue_depth = 64;
    double progress_period_s = 1.0;
    std::string summary_json;
    template <class V>
    void visit(V& v) {
      v("topics", topics,
        "topics to record, relative to dds.topic_namespace; ROS 2 topics by DDS name "
        "(rt/joint_states) or ROS 2 name (/joint_states), never prefixed (empty = every topic of "
        "a mimic or ROS 2 type found by discovery in the namespace or on rt/, also those "
        "appearing later)");
      v("output", output,
        "MCAP file to write (empty = write nothing, only measure rates and gaps)");
      v("duration_s", duration_s, "stop after this long (0 = until stopped with Ctrl-C / SIGTERM)",
        config::Range{0, 1e7});
      v("max_messages", max_messages, "stop after this many messages in total (0 = no limit)",
        config::Range{0, 2e9});
      v("discovery_s", discovery_s,
        "listen to discovery this long before subscribing; topics are looked up again every second",
        config::Range{0, 600});
      v("queue_depth", queue_depth,
        "samples queued per topic between two takes (best-effort, volatile readers)",
        config::Range{1, 100000});
      v("progress_period_s", progress_period_s, "period of the progress line (0 = none)",
        config::Range{0, 3600});
      v("summary_json", summary_json,
        "also write the final per-topic table as JSON to this file (empty = no)");
    }
  };

  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context& ctx);

 private:
  struct Topic {
    std::string relative;
    std::string full;
    std::string type;
    std::unique_ptr<Tap> tap;
    uint16_t channel = 0;
    uint32_t sequence = 0;
    uint64_t messages = 0;
    uint64_t bytes = 0;
    int64_t first_ns = 0, last_ns = 0;
  };
  void discover(Context& ctx);
  void subscribe(Context& ctx, Topic& t);
  void progress(Context& ctx);
  void print_table() const;
  void write_json() const;

  Config cfg_;
  McapWriter writer_;
  std::map<std::string, uint16_t> schema_ids_;
  // declared before topics_: the readers' data callbacks use them until the readers are destroyed
  Wakeup wakeup_;
  std::map<std::string, Topic> topics_;  // by full name
  int64_t start_mono_ns_ = 0, stop_mono_ns_ = 0, next_discovery_ns_ = 0, next_progress_ns_ = 0,
          next_flush_ns_ = 0;
  uint64_t total_messages_ = 0, total_bytes_ = 0;
  bool table_printed_ = false;
};

}  // namespace mimic::record
