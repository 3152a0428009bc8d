#pragma once
// `mimic latency compare`: saved `mimic latency` summaries side by side, as plain functions over
// the parsed JSON (no DDS, no plotting; the subcommand prints, writes and plots).
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::latency {

// One saved run.
struct Run {
  std::string label, file;
  nlohmann::json summary;
};

// Checks that `summary` (read from `file`) is a `mimic latency` summary: an object with a "hops"
// array whose entries have a string "name" and an object "latency_ms". The label is `label`, else
// the summary's own, else the file's stem. Errors name the config key (inputs) and the file.
Expected<Run> make_run(nlohmann::json summary, const std::string& file,
                       const std::optional<std::string>& label = std::nullopt);
// Reads, parses and checks every file of `inputs`; `labels` is empty or has one label per input.
Expected<std::vector<Run>> load_runs(const std::vector<std::string>& inputs,
                                     const std::vector<std::string>& labels);

struct HopName {
  std::string name, kind;  // kind: "hop" | "end_to_end"
};
struct Comparison {
  std::vector<HopName> hops;  // every hop of any run, in first-seen order
  std::string text;           // the table `compare` prints
  std::string markdown;       // the same as Markdown tables (and a table of the runs)
};
// The side-by-side tables: per run its note, clock offset and ddsperf baseline; per hop, then end
// to end, "p50 / p90 / p99 / max (count)" in ms for each run ("no data": the run has the hop but
// no sample; "-": the run has no such hop).
Comparison compare(const std::vector<Run>& runs);

// The hop called `name` in a run's summary, or nullptr.
const nlohmann::json* find_hop(const Run& r, const std::string& name);

}  // namespace mimic::latency
