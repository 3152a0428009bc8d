#pragma once
// mimic_play: republishes the messages of an MCAP recording made by mimic_record on their topics,
// with their types (mimic types: omgidl schemas; ROS 2 types: ros2msg schemas, on rt/ topics), at
// the original timing, faster, as fast as possible, or one at a time.
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mimic/core/runtime.hpp"
#include "mimic/record/mcap.hpp"

namespace mimic::record {

// One output topic, type erased: decodes a CDR payload into its IDL class and writes it.
class Publisher {
 public:
  virtual ~Publisher() = default;
  // false (with the reason) when the payload does not decode as the channel's type
  virtual bool publish(const uint8_t* cdr, size_t size, bool restamp, std::string& error) = 0;
  virtual size_t matched() const = 0;
  virtual void flush(std::chrono::milliseconds timeout) = 0;
};

class PlayNode {
 public:
  static constexpr const char* kName = "mimic_play";
  static constexpr const char* kDescription =
      "mimic_play: replays an MCAP recording of mimic_record on its topics (CDR -> IDL types -> "
      "DDS) with the "
      "original timing, faster, as fast as possible, or stepped with the Enter key.";
  static constexpr const char* kPositional = "input";

  struct Config {
    std::string input;
    bool allow_truncated = false;
    std::vector<std::string> topics;
    std::vector<std::string> exclude{"mimic/health"};
    double speed = 1.0;
    bool step = false;
    std::string qos = "command";
    bool restamp = false;
    double wait_for_readers_s = 10;
    double start_delay_s = 0.25;
    double progress_period_s = 1.0;
    template <class V>
    void visit(V& v) {
      v("input", input, "MCAP file to play (written by mimic_record)");
      v("allow_truncated", allow_truncated,
        "play a file that ends early (recorder killed before its Footer) up to its last complete "
        "record");
      v("topics", topics,
        "topics to play, relative names as recorded, ROS 2 topics by DDS name (rt/joint_states) "
        "(empty = all)");
      v("exclude", exclude,
        "topics not played (recorded health messages would look like live nodes to a monitor)");
      v("speed", speed,
        "timing factor: 1 = original timing, 4 = four times faster, 0 = as fast as possible",
        config::Range{0, 1000});
      v("step", step,
        "publish one message per line read on stdin (Enter key; 'q' quits), ignoring speed");
      v("qos", qos,
        "QoS profile of the writers (command = reliable, matches every volatile reader)",
        config::OneOf{dds::Qos::names()});
      v("restamp", restamp,
        "give each message a new header.seq / publish_stamp_ns (default: publish exactly as "
        "recorded)");
      v("wait_for_readers_s", wait_for_readers_s,
        "before playing, wait up to this long until every played topic has a matched reader (then "
        "play anyway, "
        "naming the topics without one; 0 = do not wait)",
        config::Range{0, 600});
      v("start_delay_s", start_delay_s,
        "extra wait before the first message, after the readers matched: a writer sees a reader "
        "before the reader "
        "knows the writer, and a volatile reader misses what is written in that window (no "
        "writer-side event "
        "tells when it closed); 0 = start at once",
        config::Range{0, 600});
      v("progress_period_s", progress_period_s, "period of the progress line (0 = none)",
        config::Range{0, 3600});
    }
  };

  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context& ctx);

 private:
  struct Channel {
    std::string topic;  // relative topic published on
    std::string type;
    std::unique_ptr<Publisher> publisher;  // null: not played (filtered out or unknown schema)
    std::string why_not;
    uint64_t published = 0;
    uint64_t undecodable = 0;
    uint64_t skipped = 0;
  };
  bool next_line(Context& ctx, std::string& line);  // step mode; false when none yet
  void publish(Context& ctx, const McapMessageRef& m, Channel& c);
  void progress(Context& ctx, bool force);

  Config cfg_;
  std::optional<McapReader> reader_;
  std::map<uint16_t, Channel> channels_;
  std::vector<uint8_t> payload_;
  size_t next_ = 0;
  uint64_t first_log_time_ = 0;
  int64_t t0_mono_ns_ = 0;
  int64_t next_progress_ns_ = 0;
  int64_t max_late_ns_ = 0;
  double sum_late_ns_ = 0;
  uint64_t timed_ = 0;
  std::string stdin_buffer_;
  bool stdin_eof_ = false;
  bool finished_ = false;
};

}  // namespace mimic::record
