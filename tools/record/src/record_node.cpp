// mimic_record (see record_node.hpp and ../README.md).
#include "record_node.hpp"

#include <chrono>
#include <cstdio>
#include <thread>

#include "mimic/core/clock.hpp"
#include "mimic/msg/reflect.hpp"
#include "mimic/msg/ros2_definitions.hpp"
#include "mimic/record/cdr.hpp"
#include "mimic/record/json.hpp"
#include "mimic/record/taps.hpp"
#include "mimic/ros2/names.hpp"

namespace mimic::record {
namespace {

bool is_ros2_topic(const std::string& dds_topic) { return dds_topic.rfind("rt/", 0) == 0; }

// The type column of the table: mimic types without "mimic::msg::", ROS 2 types by ROS 2 name.
std::string display_type(const std::string& type) {
  auto it = tap_types().find(type);
  if (it != tap_types().end() && it->second.ros2) return it->second.schema_name;
  return type.rfind("mimic::msg::", 0) == 0 ? type.substr(12) : type;
}

std::string human_bytes(double b) {
  char s[32];
  if (b >= 1e9)
    std::snprintf(s, sizeof s, "%.2f GB", b / 1e9);
  else if (b >= 1e6)
    std::snprintf(s, sizeof s, "%.2f MB", b / 1e6);
  else if (b >= 1e3)
    std::snprintf(s, sizeof s, "%.1f kB", b / 1e3);
  else
    std::snprintf(s, sizeof s, "%.0f B", b);
  return s;
}

}  // namespace

void RecordNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  for (auto& t : cfg_.topics) {
    if (t.empty()) throw config::ConfigError("topics: empty topic name");
    if (t[0] == '/') {  // a ROS 2 name: its DDS topic rt/...
      auto dds = ros2::dds_topic(t);
      if (!dds) throw config::ConfigError("topics: " + dds.error().message);
      t = *dds;
    }
  }
  if (!cfg_.output.empty()) {
    try {
      writer_.open(
          cfg_.output, "",
          std::string("mimic_record 0.1 (") + dds::to_string(ctx.participant().vendor()) + " DDS)");
    } catch (const McapError& e) {
      throw StartError(e.what());
    }
  }
}

void RecordNode::activate(Context& ctx) {
  const int64_t until = mono_now_ns() + seconds_to_ns(cfg_.discovery_s);
  while (mono_now_ns() < until && !ctx.stop_requested())
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  discover(ctx);
  start_mono_ns_ = mono_now_ns();
  stop_mono_ns_ = cfg_.duration_s > 0 ? start_mono_ns_ + seconds_to_ns(cfg_.duration_s) : 0;
  next_discovery_ns_ = start_mono_ns_ + 1'000'000'000LL;
  next_progress_ns_ = start_mono_ns_ + seconds_to_ns(cfg_.progress_period_s);
  char duration[64] = "";
  if (cfg_.duration_s > 0) std::snprintf(duration, sizeof duration, " for %g s", cfg_.duration_s);
  std::printf("mimic_record: recording %zu topic(s) to %s%s\n", topics_.size(),
              cfg_.output.empty() ? "(nothing: measuring only)" : cfg_.output.c_str(), duration);
  std::fflush(stdout);
}

void RecordNode::discover(Context& ctx) {
  auto& p = ctx.participant();
  const auto endpoints = p.discovered_endpoints();
  const std::string ns = p.config().topic_namespace;
  const std::string prefix = ns.empty() ? "" : ns + "/";
  auto add = [&](const std::string& rel, const std::string& full, const std::string& type) {
    auto& t = topics_[full];
    if (t.tap) return;
    t.relative = rel;
    t.full = full;
    if (type.empty()) return;  // listed but not (yet) discovered
    if (tap_types().count(type) == 0) {
      if (t.type != type)
        log().warn("{}: type {} is neither a mimic nor a ROS 2 message; not recorded", full, type);
      t.type = type;
      return;
    }
    t.type = type;
    subscribe(ctx, t);
  };
  if (cfg_.topics.empty()) {
    // every topic of a known type in the namespace, and every ROS 2 topic (rt/...: the facade
    // never prefixes those, so they are outside any namespace). Not ROS 2's graph
    // (ros_discovery_info, what `ros2 node list` reads): rosbag2 does not record it either, and
    // played back it would announce nodes that are gone; listed in `topics`, it is recorded.
    for (const auto& e : endpoints) {
      if (tap_types().count(e.type) == 0 || e.topic == "ros_discovery_info") continue;
      if (is_ros2_topic(e.topic))
        add(e.topic, e.topic, e.type);
      else if (prefix.empty() || e.topic.rfind(prefix, 0) == 0)
        add(e.topic.substr(prefix.size()), e.topic, e.type);
    }
  } else {
    for (const auto& rel : cfg_.topics) {
      const std::string full = p.full_topic(rel);
      std::string type;
      for (const auto& e : endpoints) {
        if (e.topic == full && tap_types().count(e.type) != 0) type = e.type;
      }
      if (type.empty()) {
        for (const auto& e : endpoints) {
          if (e.topic == full) type = e.type;
        }
      }
      add(rel, full, type);
    }
  }
}

void RecordNode::subscribe(Context& ctx, Topic& t) {
  auto& p = ctx.participant();
  dds::Qos qos{"record", dds::Qos::Reliability::best_effort, dds::Qos::Durability::volatile_,
               cfg_.queue_depth};
  const TapType& rt = tap_types().at(t.type);
  t.tap = rt.make(p, t.relative, qos, [this] { wakeup_.notify(); });
  if (writer_.is_open()) {
    auto it = schema_ids_.find(t.type);
    if (it == schema_ids_.end()) {
      it = schema_ids_
               .emplace(t.type,
                        writer_.add_schema(rt.schema_name, rt.schema_encoding, *rt.schema_data))
               .first;
    }
    // A ROS 2 topic's channel is named as rosbag2 names it ("/joint_states"), every other
    // channel by its full DDS name; mimic.topic is what mimic_play publishes on.
    const auto ros_name = ros2::ros_topic(t.full);
    std::map<std::string, std::string> meta{{"mimic.topic", t.relative},
                                            {"mimic.namespace", p.config().topic_namespace},
                                            {"mimic.type", t.type},
                                            {"mimic.dds_vendor", dds::to_string(p.vendor())}};
    // the MCAP ros2 profile's required channel metadata: the writers' QoS as rosbag2 records it
    // (a YAML list); discovery does not tell mimic the writers' QoS, so the list is empty
    if (rt.ros2) meta.emplace("offered_qos_profiles", "[]");
    t.channel = writer_.add_channel(it->second, ros_name ? *ros_name : t.full, "cdr", meta);
  }
  std::printf("mimic_record: subscribed %s (%s)\n", t.full.c_str(), t.type.c_str());
  std::fflush(stdout);
}

StepResult RecordNode::step(Context& ctx) {
  if (mono_now_ns() >= next_discovery_ns_) {
    discover(ctx);
    next_discovery_ns_ += 1'000'000'000LL;
  }
  wakeup_.wait_for(std::chrono::milliseconds(50));
  for (auto& [name, t] : topics_) {
    if (!t.tap) continue;
    t.tap->drain([&](const std::vector<uint8_t>& cdr, int64_t publish_ns) {
      const int64_t now = wall_now_ns();
      if (t.messages == 0) t.first_ns = now;
      t.last_ns = now;
      ++t.messages;
      t.bytes += cdr.size();
      ++total_messages_;
      total_bytes_ += cdr.size();
      if (writer_.is_open()) {
        // publish_time: the mimic header's publish stamp; without one (ROS 2 types) the log time,
        // as the MCAP spec asks and rosbag2 writes (header.stamp stays in the payload)
        writer_.write_message(t.channel, ++t.sequence, static_cast<uint64_t>(now),
                              static_cast<uint64_t>(publish_ns > 0 ? publish_ns : now), cdr.data(),
                              cdr.size());
      }
    });
    if (cfg_.max_messages > 0 && total_messages_ >= static_cast<uint64_t>(cfg_.max_messages)) break;
  }
  progress(ctx);
  if (cfg_.max_messages > 0 && total_messages_ >= static_cast<uint64_t>(cfg_.max_messages))
    return StepResult::done;
  if (stop_mono_ns_ != 0 && mono_now_ns() >= stop_mono_ns_) return StepResult::done;
  return StepResult::running;
}

void RecordNode::progress(Context& ctx) {
  ctx.set_counter("messages", total_messages_);
  ctx.set_counter("bytes", total_bytes_);
  ctx.set_counter("topics", topics_.size());
  uint64_t writers =
      0;  // writers matched by the recording readers: a publisher knows it is recorded
  for (const auto& [n, t] : topics_) writers += t.tap ? t.tap->matched() : 0;
  ctx.set_counter("matched_writers", writers);
  if (mono_now_ns() >= next_flush_ns_) {  // a recorder killed later still leaves this much readable
    if (writer_.is_open()) writer_.flush();
    next_flush_ns_ = mono_now_ns() + 1'000'000'000LL;
  }
  if (cfg_.progress_period_s <= 0 || mono_now_ns() < next_progress_ns_) return;
  next_progress_ns_ += seconds_to_ns(cfg_.progress_period_s);
  uint64_t gaps = 0;
  size_t subscribed = 0;
  for (const auto& [n, t] : topics_) {
    if (t.tap) {
      gaps += t.tap->gaps();
      ++subscribed;
    }
  }
  std::printf("mimic_record: %.1f s  %llu messages  %s  %zu topics  %llu gaps\n",
              static_cast<double>(mono_now_ns() - start_mono_ns_) / 1e9,
              static_cast<unsigned long long>(total_messages_),
              human_bytes(static_cast<double>(total_bytes_)).c_str(), subscribed,
              static_cast<unsigned long long>(gaps));
  std::fflush(stdout);
}

void RecordNode::deactivate(Context& ctx) {
  // take what is still queued, then close the file
  cfg_.max_messages = 0;
  stop_mono_ns_ = 0;
  next_discovery_ns_ = INT64_MAX;
  next_progress_ns_ = INT64_MAX;
  wakeup_.notify();
  step(ctx);
  if (writer_.is_open()) {
    try {
      writer_.close();
    } catch (const McapError& e) {
      log().error("{}", e.what());
      throw;
    }
  }
  print_table();
  if (!cfg_.summary_json.empty()) write_json();
}

void RecordNode::write_json() const {
  FILE* f = std::fopen(cfg_.summary_json.c_str(), "w");
  if (f == nullptr) {
    log().error("summary_json: cannot write {}", cfg_.summary_json);
    return;
  }
  const double elapsed = static_cast<double>(mono_now_ns() - start_mono_ns_) / 1e9;
  std::fprintf(
      f,
      "{\n  \"output\": %s,\n  \"duration_s\": %.3f,\n  \"messages\": %llu,\n  \"bytes\": %llu,\n",
      json_string(cfg_.output).c_str(), elapsed, static_cast<unsigned long long>(total_messages_),
      static_cast<unsigned long long>(total_bytes_));
  std::fprintf(f, "  \"topics\": [");
  bool first = true;
  for (const auto& [name, t] : topics_) {
    const double span = static_cast<double>(t.last_ns - t.first_ns) / 1e9;
    const double rate =
        t.messages > 1 && span > 0 ? static_cast<double>(t.messages - 1) / span : 0.0;
    std::fprintf(f,
                 "%s\n    {\"topic\": %s, \"dds_topic\": %s, \"type\": %s, \"recorded\": %s, "
                 "\"messages\": %llu, "
                 "\"rate_hz\": %.3f, \"bytes\": %llu, \"gaps\": %llu, \"out_of_order\": %llu, "
                 "\"malformed\": %llu, "
                 "\"writers\": %zu}",
                 first ? "" : ",", json_string(t.relative).c_str(), json_string(t.full).c_str(),
                 json_string(t.type).c_str(), t.tap ? "true" : "false",
                 static_cast<unsigned long long>(t.messages), rate,
                 static_cast<unsigned long long>(t.bytes),
                 static_cast<unsigned long long>(t.tap ? t.tap->gaps() : 0),
                 static_cast<unsigned long long>(t.tap ? t.tap->out_of_order() : 0),
                 static_cast<unsigned long long>(t.tap ? t.tap->malformed() : 0),
                 t.tap ? t.tap->matched() : 0);
    first = false;
  }
  std::fprintf(f, "\n  ]\n}\n");
  std::fclose(f);
}

void RecordNode::print_table() const {
  const double elapsed = static_cast<double>(mono_now_ns() - start_mono_ns_) / 1e9;
  std::printf("%-36s %-26s %9s %9s %11s %7s %5s %9s %7s\n", "topic", "type", "messages", "rate_hz",
              "bytes", "gaps", "ooo", "malformed", "writers");
  for (const auto& [name, t] : topics_) {
    const double span = static_cast<double>(t.last_ns - t.first_ns) / 1e9;
    const double rate =
        t.messages > 1 && span > 0 ? static_cast<double>(t.messages - 1) / span : 0.0;
    std::string type = t.type.empty() ? "(not found)" : display_type(t.type);
    if (!t.tap && !t.type.empty()) type += " (not recorded)";
    std::printf("%-36s %-26s %9llu %9.1f %11llu %7llu %5llu %9llu %7zu\n", t.relative.c_str(),
                type.c_str(), static_cast<unsigned long long>(t.messages), rate,
                static_cast<unsigned long long>(t.bytes),
                static_cast<unsigned long long>(t.tap ? t.tap->gaps() : 0),
                static_cast<unsigned long long>(t.tap ? t.tap->out_of_order() : 0),
                static_cast<unsigned long long>(t.tap ? t.tap->malformed() : 0),
                t.tap ? t.tap->matched() : 0);
  }
  std::printf("total: %llu messages, %s in %.1f s (%.0f msg/s, %s/s)%s%s\n",
              static_cast<unsigned long long>(total_messages_),
              human_bytes(static_cast<double>(total_bytes_)).c_str(), elapsed,
              elapsed > 0 ? static_cast<double>(total_messages_) / elapsed : 0.0,
              human_bytes(elapsed > 0 ? static_cast<double>(total_bytes_) / elapsed : 0.0).c_str(),
              cfg_.output.empty() ? "" : " -> ", cfg_.output.c_str());
  std::fflush(stdout);
}

}  // namespace mimic::record
