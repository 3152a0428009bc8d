#pragma once
// The samples `mimic latency` keeps per stage and the hops computed from them: consecutive stages
// of a path matched by source stamp, the other host's stamps moved onto this host's clock
// (docs/latency.md, "Matching"). No DDS: the subcommand's readers feed StageSamples::add.
#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "mimic/latency/counting.hpp"

namespace mimic::latency {

struct StageSamples {
  size_t def = 0;  // index in kStages
  std::string topic, host;
  uint64_t samples = 0;
  FirstPerSource first;
  std::unordered_map<int64_t, int64_t> stamp_by_source;
  std::vector<int64_t> sources;  // first-per-source, in arrival order
  uint64_t overflow = 0;         // first-per-source samples past max_sources: counted only

  // Counts a sample; keeps the stage stamp of the first sample of each source stamp while fewer
  // than max_sources are kept.
  void add(int64_t source_ns, int64_t stamp_ns, size_t max_sources);
};

struct Hop {
  std::string name, path, kind, from_host, to_host;  // kind: "hop" | "end_to_end"
  int from = -1;                                     // stage index, -1 = the source stamp
  int to = 0;
  bool crosses = false, corrected = false;
  uint64_t unmatched = 0, negative = 0;
  std::vector<double> ms, t_s;  // latency, and time of its source stamp since the path's first
};

struct HopOptions {
  std::string local_host;           // the host this tool runs on
  std::string control_source_host;  // host whose clock stamps the control path's source stamps
  std::string video_source_host;    // the same for the video path (the capture stamps)
  double skip_s = 0;                // leave out source stamps this long after the path's first
  double offset_ns = 0;             // other host's clock - this host's clock
  bool corrected = false;           // apply offset_ns to the other host's stamps
};

// Per path (control, then video) of the stages present, in kStages order: a hop per stage from
// the one before it (the first from the source stamp), then, with two or more stages, end to end
// source -> joint_command (when it is not the last) and source -> the last stage.
std::vector<Hop> compute_hops(const std::vector<StageSamples>& stages, const HopOptions& o);

// The hop table of the report (header line and one line per hop, figures in ms).
std::string hop_table(const std::vector<Hop>& hops);
// A hop as in the summary JSON's "hops" array.
nlohmann::json to_json(const Hop& h);

}  // namespace mimic::latency
