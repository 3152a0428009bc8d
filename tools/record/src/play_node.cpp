// mimic_play (see play_node.hpp and ../README.md).
#include "play_node.hpp"

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <set>
#include <thread>

#include "mimic/core/ticker.hpp"
#include "mimic/msg/reflect.hpp"
#include "mimic/msg/ros2_definitions.hpp"
#include "mimic/record/cdr.hpp"
#include "mimic/ros2/names.hpp"

namespace mimic::record {
namespace {

template <class T>
class TypedPublisher : public Publisher {
 public:
  TypedPublisher(dds::Participant& p, const std::string& topic, const dds::Qos& qos)
      : writer_(p.writer<T>(topic, qos)) {}
  bool publish(const uint8_t* cdr, size_t size, bool restamp, std::string& error) override {
    if (!deserialize_cdr(cdr, size, msg_, error)) return false;
    return restamp ? writer_->write(msg_) : writer_->write_verbatim(msg_);
  }
  size_t matched() const override { return writer_->matched_readers(); }
  void flush(std::chrono::milliseconds timeout) override { writer_->flush(timeout); }

 private:
  std::unique_ptr<dds::Writer<T>> writer_;
  T msg_;
};

using PublisherFactory = std::unique_ptr<Publisher> (*)(dds::Participant&, const std::string&,
                                                        const dds::Qos&);

template <class T>
std::unique_ptr<Publisher> make_publisher(dds::Participant& p, const std::string& topic,
                                          const dds::Qos& qos) {
  return std::make_unique<TypedPublisher<T>>(p, topic, qos);
}

template <class... Ts>
std::map<std::string, PublisherFactory> publisher_table(msg::TypeList<Ts...>) {
  return {{msg::TypeName<Ts>::value, &make_publisher<Ts>}...};
}

const std::map<std::string, PublisherFactory>& publishers() {
  static const auto table = publisher_table(msg::EveryMessage{});
  return table;
}

// Schema encoding ros2msg (mimic_record's ROS 2 channels, rosbag2's): by ROS 2 name
// ("sensor_msgs/msg/JointState").
template <class... Ts>
std::map<std::string, PublisherFactory> ros2_publisher_table(msg::TypeList<Ts...>) {
  return {{msg::Ros2Definition<Ts>::name, &make_publisher<Ts>}...};
}

const std::map<std::string, PublisherFactory>& ros2_publishers() {
  static const auto table = ros2_publisher_table(msg::Ros2Messages{});
  return table;
}

}  // namespace

void PlayNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  if (cfg_.input.empty()) throw config::ConfigError("input: required (mimic_play FILE.mcap)");
  auto qos = dds::Qos::by_name(cfg_.qos);
  if (!qos) throw config::ConfigError(qos.error().message);
  // as fast as possible, a reliable writer must keep what it has not delivered yet: a shallow
  // keep-last history would overwrite unacknowledged samples
  if (cfg_.speed == 0 && qos->reliability == dds::Qos::Reliability::reliable)
    qos->depth = std::max(qos->depth, 1000);
  try {
    reader_.emplace(cfg_.input, cfg_.allow_truncated);
  } catch (const McapError& e) {
    std::string what = e.what();
    if (!cfg_.allow_truncated && what.find("truncated") != std::string::npos) {
      what += "; --set allow_truncated=true plays it up to its last complete record";
    }
    throw StartError(what);
  }
  if (!reader_->truncated().empty()) {
    log().warn("{}; playing the {} complete message(s) before that (allow_truncated)",
               reader_->truncated(), reader_->messages().size());
  }
  std::map<uint16_t, uint64_t> counts;
  for (const auto& m : reader_->messages()) ++counts[m.channel_id];
  const std::set<std::string> wanted(cfg_.topics.begin(), cfg_.topics.end());
  const std::set<std::string> excluded(cfg_.exclude.begin(), cfg_.exclude.end());
  uint64_t playable = 0;
  for (const auto& [id, ch] : reader_->channels()) {
    Channel c;
    auto s = reader_->schemas().find(ch.schema_id);
    c.type = s != reader_->schemas().end() ? s->second.name : "";
    const bool ros2 = s != reader_->schemas().end() && s->second.encoding == "ros2msg";
    // the topic: mimic.topic as recorded; else, for a ROS 2 channel ("/joint_states", as rosbag2
    // names it), its DDS topic "rt/joint_states"; else the channel's topic
    auto meta = ch.metadata.find("mimic.topic");
    std::string bad_name;
    if (meta != ch.metadata.end() && !meta->second.empty()) {
      c.topic = meta->second;
    } else if (auto dds = ros2 ? ros2::dds_topic(ch.topic) : Expected<std::string>(ch.topic)) {
      c.topic = *dds;
    } else {
      c.topic = ch.topic;
      bad_name = dds.error().message;
    }
    const auto& table = ros2 ? ros2_publishers() : publishers();
    auto factory = table.find(c.type);
    if (!wanted.empty() && wanted.count(c.topic) == 0) {
      c.why_not = "not in topics";
    } else if (excluded.count(c.topic) != 0) {
      c.why_not = "excluded";
    } else if (s == reader_->schemas().end()) {
      c.why_not = "channel has no schema";
    } else if ((s->second.encoding != "omgidl" && !ros2) || ch.message_encoding != "cdr") {
      c.why_not = "unsupported encoding " + s->second.encoding + "/" + ch.message_encoding +
                  " (need omgidl/cdr or ros2msg/cdr)";
    } else if (factory == table.end()) {
      c.why_not = "unknown schema '" + c.type + "' (" +
                  (ros2 ? "not a ROS 2 type mimic has" : "not a mimic message type") + ")";
    } else if (!bad_name.empty()) {
      c.why_not = bad_name;
    } else {
      c.publisher = factory->second(ctx.participant(), c.topic, *qos);
      playable += counts[id];
    }
    if (!c.publisher && c.why_not != "not in topics" && c.why_not != "excluded") {
      log().error("channel {} ({}): {}; its {} message(s) are skipped", id, ch.topic, c.why_not,
                  counts[id]);
    }
    channels_.emplace(id, std::move(c));
  }
  for (const auto& t : wanted) {
    bool found = false;
    for (const auto& [id, c] : channels_) found = found || c.topic == t;
    if (!found) log().warn("topics: '{}' is not in {}", t, cfg_.input);
  }
  if (playable == 0) {
    throw StartError(cfg_.input + ": nothing to play (" +
                     std::to_string(reader_->messages().size()) +
                     " message(s), none on a playable channel)");
  }
  if (!reader_->messages().empty()) {
    first_log_time_ = reader_->messages().front().log_time;
    for (const auto& m : reader_->messages())
      first_log_time_ = std::min(first_log_time_, m.log_time);
  }
}

void PlayNode::activate(Context& ctx) {
  if (cfg_.wait_for_readers_s > 0) {
    const int64_t until = mono_now_ns() + seconds_to_ns(cfg_.wait_for_readers_s);
    std::string unmatched;
    while (!ctx.stop_requested()) {
      unmatched.clear();
      for (const auto& [id, c] : channels_) {
        if (c.publisher && c.publisher->matched() == 0)
          unmatched += (unmatched.empty() ? "" : ", ") + c.topic;
      }
      if (unmatched.empty() || mono_now_ns() >= until) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (!unmatched.empty() && !ctx.stop_requested()) {
      log().warn("no reader matched {} after {} s (wait_for_readers_s); playing anyway", unmatched,
                 cfg_.wait_for_readers_s);
    }
  }
  const int64_t delay_until = mono_now_ns() + seconds_to_ns(cfg_.start_delay_s);
  while (mono_now_ns() < delay_until && !ctx.stop_requested())
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  size_t topics = 0;
  for (const auto& [id, c] : channels_) topics += c.publisher ? 1 : 0;
  const auto& msgs = reader_->messages();
  const double span_s =
      msgs.empty() ? 0 : static_cast<double>(msgs.back().log_time - first_log_time_) / 1e9;
  char mode[64];
  if (cfg_.step)
    std::snprintf(mode, sizeof mode, "stepped: Enter publishes the next message, q quits");
  else if (cfg_.speed > 0)
    std::snprintf(mode, sizeof mode, "speed %g", cfg_.speed);
  else
    std::snprintf(mode, sizeof mode, "as fast as possible");
  std::printf("mimic_play: playing %zu message(s) on %zu topic(s) from %s (%.1f s recorded, %s)\n",
              msgs.size(), topics, cfg_.input.c_str(), span_s, mode);
  std::fflush(stdout);
  t0_mono_ns_ = mono_now_ns();
  next_progress_ns_ = t0_mono_ns_ + seconds_to_ns(cfg_.progress_period_s);
}

bool PlayNode::next_line(Context& ctx, std::string& line) {
  (void)ctx;
  while (true) {
    const auto nl = stdin_buffer_.find('\n');
    if (nl != std::string::npos) {
      line = stdin_buffer_.substr(0, nl);
      stdin_buffer_.erase(0, nl + 1);
      return true;
    }
    if (stdin_eof_) return false;
    pollfd p{STDIN_FILENO, POLLIN, 0};
    if (poll(&p, 1, 100) <= 0) return false;
    char buf[256];
    const ssize_t n = read(STDIN_FILENO, buf, sizeof buf);
    if (n <= 0) {
      stdin_eof_ = true;
      return false;
    }
    stdin_buffer_.append(buf, static_cast<size_t>(n));
  }
}

void PlayNode::publish(Context& ctx, const McapMessageRef& m, Channel& c) {
  (void)ctx;
  reader_->read(m, payload_);
  std::string error;
  if (c.publisher->publish(payload_.data(), payload_.size(), cfg_.restamp, error)) {
    ++c.published;
  } else {
    ++c.undecodable;
    static RateLimit rl(1.0);
    if (rl.ready()) {
      log().warn("{} message #{} (channel sequence {}): {}; skipped", c.topic, next_ + 1,
                 m.sequence, error);
    }
  }
}

StepResult PlayNode::step(Context& ctx) {
  const auto& msgs = reader_->messages();
  const int64_t step_until = mono_now_ns() + 50'000'000;
  while (next_ < msgs.size()) {
    const McapMessageRef& m = msgs[next_];
    Channel& c = channels_.at(m.channel_id);
    if (!c.publisher) {
      ++c.skipped;
      ++next_;
      continue;
    }
    if (cfg_.step) {
      std::string line;
      if (!next_line(ctx, line)) {
        if (stdin_eof_) {
          std::printf("mimic_play: stdin closed, stopping after %zu of %zu message(s)\n", next_,
                      msgs.size());
          std::fflush(stdout);
          return StepResult::done;
        }
        return StepResult::running;
      }
      if (line == "q" || line == "quit") return StepResult::done;
      publish(ctx, m, c);
      std::printf("mimic_play: step %zu/%zu %s (%s) log_time %llu\n", next_ + 1, msgs.size(),
                  c.topic.c_str(), c.type.c_str(), static_cast<unsigned long long>(m.log_time));
      std::fflush(stdout);
      ++next_;
      return StepResult::running;
    }
    if (cfg_.speed > 0) {
      const int64_t due =
          t0_mono_ns_ +
          static_cast<int64_t>(static_cast<double>(m.log_time - first_log_time_) / cfg_.speed);
      const int64_t now = mono_now_ns();
      if (now < due) {
        sleep_until_mono_ns(std::min<int64_t>(due, now + 50'000'000));
        if (mono_now_ns() < due) return StepResult::running;
      }
      const int64_t late = mono_now_ns() - due;
      max_late_ns_ = std::max(max_late_ns_, late);
      sum_late_ns_ += static_cast<double>(late);
      ++timed_;
    }
    publish(ctx, m, c);
    ++next_;
    if (mono_now_ns() > step_until || ctx.stop_requested()) break;
  }
  progress(ctx, false);
  if (next_ >= msgs.size()) {
    finished_ = true;
    return StepResult::done;
  }
  return StepResult::running;
}

void PlayNode::progress(Context& ctx, bool force) {
  uint64_t published = 0, undecodable = 0;
  for (const auto& [id, c] : channels_) {
    published += c.published;
    undecodable += c.undecodable;
  }
  ctx.set_counter("published", published);
  ctx.set_counter("undecodable", undecodable);
  if (!force && (cfg_.progress_period_s <= 0 || mono_now_ns() < next_progress_ns_)) return;
  next_progress_ns_ = mono_now_ns() + seconds_to_ns(cfg_.progress_period_s);
  std::printf("mimic_play: %.1f s  %zu/%zu messages  %llu published  %llu undecodable\n",
              static_cast<double>(mono_now_ns() - t0_mono_ns_) / 1e9, next_,
              reader_->messages().size(), static_cast<unsigned long long>(published),
              static_cast<unsigned long long>(undecodable));
  std::fflush(stdout);
}

void PlayNode::deactivate(Context& ctx) {
  for (auto& [id, c] : channels_) {
    if (c.publisher) c.publisher->flush(std::chrono::milliseconds(1000));
  }
  progress(ctx, true);
  std::printf("%-36s %-26s %9s %11s %9s %7s\n", "topic", "type", "published", "undecodable",
              "skipped", "readers");
  uint64_t published = 0, undecodable = 0, skipped = 0;
  for (const auto& [id, c] : channels_) {
    std::string type = c.type.rfind("mimic::msg::", 0) == 0 ? c.type.substr(12) : c.type;
    std::printf(
        "%-36s %-26s %9llu %11llu %9llu %7zu%s%s\n", c.topic.c_str(), type.c_str(),
        static_cast<unsigned long long>(c.published),
        static_cast<unsigned long long>(c.undecodable), static_cast<unsigned long long>(c.skipped),
        c.publisher ? c.publisher->matched() : 0, c.why_not.empty() ? "" : "  ", c.why_not.c_str());
    published += c.published;
    undecodable += c.undecodable;
    skipped += c.skipped;
  }
  std::printf("mimic_play: %s: %llu published, %llu undecodable, %llu skipped in %.2f s",
              finished_ ? "done" : "stopped", static_cast<unsigned long long>(published),
              static_cast<unsigned long long>(undecodable),
              static_cast<unsigned long long>(skipped),
              static_cast<double>(mono_now_ns() - t0_mono_ns_) / 1e9);
  if (timed_ > 0) {
    std::printf(", lateness mean %.3f ms max %.3f ms",
                sum_late_ns_ / static_cast<double>(timed_) / 1e6,
                static_cast<double>(max_late_ns_) / 1e6);
  }
  std::printf("\n");
  std::fflush(stdout);
}

}  // namespace mimic::record
