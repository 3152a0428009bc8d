#pragma once
// The raw DDS baseline of `mimic latency`: `ddsperf ping` (Cyclone's ddsperf, Debian package
// cyclonedds-tools) against a `ddsperf pong` on the peer, started as a child process, and the
// parser of what it prints. No DDS: the Cyclone configuration comes in as XML text.
#include <sys/types.h>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace mimic::latency {

// Round-trip figures from ddsperf's output, in microseconds.
struct DdsperfStats {
  size_t windows = 0;   // one-second windows used
  long roundtrips = 0;  // round trips in them
  double rtt_p50_us = 0, rtt_p90_us = 0, rtt_p99_us = 0, rtt_max_us = 0, rtt_mean_us = 0;
};
// ddsperf prints, once a second per peer: "... size S mean Xus min Xus 50% Xus 90% Xus 99% Xus max
// Xus cnt N", where the latency is half the round trip. Only lines of payload `size` with a 50%
// figure and a positive count are windows. The first window (discovery, warm-up) is dropped when
// there are more; figures are the median of the windows' values x 2 (max: the largest).
// nullopt: no such window (no pong answered, or text that is not ddsperf's).
std::optional<DdsperfStats> parse_ddsperf(const std::string& text, int size);
// {"windows", "roundtrips", "rtt_us": {"p50", "p90", "p99", "max", "mean"}}
nlohmann::json to_json(const DdsperfStats& s);

// What `ddsperf ping` is started with (the `ddsperf` section of `mimic latency`'s config).
struct DdsperfPing {
  std::string exe = "ddsperf";  // name on PATH or path
  int domain_id = 1;
  double rate_hz = 100;  // 0 = back to back
  int size = 1024;       // payload bytes
  double duration_s = 10;
  std::string cyclone_xml;  // handed to ddsperf as CYCLONEDDS_URI
};
// argv of the ping: exe -i <domain> -D <duration> ping [<rate>Hz] size <size>
std::vector<std::string> ddsperf_ping_args(const std::string& exe_path, const DdsperfPing& p);
// The report's note when ddsperf's output held no round trip: the question to ask and the last
// 300 characters of the output on one line.
std::string no_roundtrip_note(const std::string& output);

// One `ddsperf ping` run. Warnings are logged and kept in the result's "note".
class DdsperfRun {
 public:
  DdsperfRun() = default;
  DdsperfRun(const DdsperfRun&) = delete;
  DdsperfRun& operator=(const DdsperfRun&) = delete;
  ~DdsperfRun() { stop(); }
  // Starts `ddsperf ping`; on failure the reason is kept for the result and nothing runs.
  void start(const DdsperfPing& p);
  // Waits for ddsperf to end (at most its duration + 10 s), then parses its output: the summary
  // JSON's "ddsperf" object ("enabled", "ran", "size", "rate_hz", "domain_id", "exe", "command",
  // "exit_code", "note" and the parsed figures).
  nlohmann::json finish();
  // Ends a running ddsperf (SIGTERM, then SIGKILL after 2 s) and removes its files.
  void stop();
  bool started() const { return result_.contains("enabled"); }

 private:
  void note(const std::string& s);
  void cleanup_files();
  DdsperfPing ping_;
  nlohmann::json result_ = nlohmann::json::object();
  pid_t pid_ = -1;
  int64_t start_mono_ = 0;
  std::string xml_path_, log_path_;
};

}  // namespace mimic::latency
