#include "mimic/learning/evaluation.hpp"
#include "mimic/core/clock.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "mimic/learning/predictor.hpp"

namespace mimic::learning {

Expected<JointErrors> evaluate(const JointModel& model, const Dataset& d, JointTrace* trace) {
  const int j = d.joint_index(model.joint);
  if (j < 0) return fail("joint '" + model.joint + "' is not in the dataset");
  auto pred = WindowedPredictor::create(model, d.feature_names);
  if (!pred) return tl::unexpected(pred.error());
  const double range = d.ranges[static_cast<size_t>(j)].span();
  const double period = d.rate_hz > 0.0 ? 1.0 / d.rate_hz : 1.0;
  JointErrors e;
  double sum = 0.0, sq = 0.0, t_offset = 0.0;
  if (trace) *trace = {};
  for (const auto& m : d.motions) {
    pred->reset();
    if (m.samples.empty()) continue;
    const int64_t t0 = m.samples.front().stamp_ns;
    const bool stamped = m.samples.back().stamp_ns > t0;
    if (trace) {
      trace->motion_start_s.push_back(t_offset);
      trace->motion_labels.push_back(m.name + "#" + std::to_string(m.repetition));
    }
    double t_last = 0.0;
    for (size_t s = 0; s < m.samples.size(); ++s) {
      const Sample& smp = m.samples[s];
      const double t = stamped ? ns_to_seconds(smp.stamp_ns - t0) : static_cast<double>(s) * period;
      t_last = t;
      const auto y = pred->predict(smp.features);
      if (!y) continue;
      const double a = smp.joints[static_cast<size_t>(j)];
      const double err = std::abs(*y - a);
      sum += err;
      sq += err * err;
      e.max_error_pct = std::max(e.max_error_pct, err / range * 100.0);
      ++e.samples;
      if (trace) {
        trace->time_s.push_back(t_offset + t);
        trace->data_rad.push_back(a);
        trace->model_rad.push_back(*y);
      }
    }
    t_offset += t_last + period;
  }
  if (e.samples == 0)
    return fail("joint '" + model.joint + "': no samples with finite inputs to evaluate");
  e.mean_error_pct = sum / static_cast<double>(e.samples) / range * 100.0;
  e.rmse_rad = std::sqrt(sq / static_cast<double>(e.samples));
  return e;
}

namespace {

nlohmann::json opt(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

std::string fmt_pct(const std::optional<double>& v) {
  if (!v) return "      -";
  char b[32];
  std::snprintf(b, sizeof b, "%7.2f", *v);
  return b;
}

std::string compact_pct(const std::optional<double>& v) {
  if (!v) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", *v);
  return b;
}

}  // namespace

std::string to_json(const Report& r) {
  nlohmann::json j;
  j["robot"] = r.robot;
  j["train_motions"] = r.train_motions;
  j["heldout_motions"] = r.heldout_motions;
  j["train_samples"] = r.train_samples;
  j["heldout_samples"] = r.heldout_samples;
  j["heldout"] = r.heldout;
  j["hidden"] = r.hidden;
  j["window"] = r.window;
  j["stride"] = r.stride;
  j["wall_seconds"] = r.wall_seconds;
  j["kernel_isa"] = r.kernel_isa;
  j["paper_mean_error_pct"] = 5.55;
  auto& rows = j["joints"] = nlohmann::json::array();
  for (const auto& row : r.rows) {
    rows.push_back({{"joint", row.joint},
                    {"trainer", row.trainer},
                    {"range_rad", row.range_rad},
                    {"inputs", row.inputs},
                    {"train_samples", row.train_samples},
                    {"heldout_samples", row.heldout_samples},
                    {"train_error_pct", row.train_error_pct},
                    {"heldout_error_pct", opt(row.heldout_error_pct)},
                    {"heldout_max_error_pct", opt(row.heldout_max_error_pct)},
                    {"seconds", row.seconds},
                    {"evaluations", row.evaluations},
                    {"selected", row.selected}});
  }
  auto& sum = j["summary"] = nlohmann::json::array();
  for (const auto& s : r.summary)
    sum.push_back({{"trainer", s.trainer},
                   {"mean_train_error_pct", s.mean_train_error_pct},
                   {"mean_heldout_error_pct", opt(s.mean_heldout_error_pct)},
                   {"seconds", s.seconds}});
  return j.dump(2) + "\n";
}

std::string to_table(const Report& r) {
  std::string out;
  char line[256];
  std::snprintf(
      line, sizeof line,
      "robot %s: %zu training motions (%zu samples), %zu held-out motions (%zu samples)\n",
      r.robot.c_str(), r.train_motions, r.train_samples, r.heldout_motions, r.heldout_samples);
  out += line;
  std::snprintf(line, sizeof line, "%-24s %-5s %7s %9s %9s %9s %8s %9s\n", "joint", "train",
                "inputs", "train %", "held %", "max %", "seconds", "evals");
  out += line;
  for (const auto& row : r.rows) {
    std::snprintf(line, sizeof line, "%-24s %-5s %7zu %9.2f %9s %9s %8.3f %9llu%s\n",
                  row.joint.c_str(), row.trainer.c_str(), row.inputs, row.train_error_pct,
                  fmt_pct(row.heldout_error_pct).c_str(),
                  fmt_pct(row.heldout_max_error_pct).c_str(), row.seconds,
                  static_cast<unsigned long long>(row.evaluations),
                  row.selected && r.summary.size() > 1 ? "  *" : "");
    out += line;
  }
  for (const auto& s : r.summary) {
    std::snprintf(line, sizeof line,
                  "mean %-5s train %.2f %% held-out %s %% of range (seed 000: 5.55 %%), %.2f s\n",
                  s.trainer.c_str(), s.mean_train_error_pct,
                  compact_pct(s.mean_heldout_error_pct).c_str(), s.seconds);
    out += line;
  }
  std::snprintf(line, sizeof line, "wall time %.3f s (kernel %s)%s\n", r.wall_seconds,
                r.kernel_isa.c_str(),
                r.summary.size() > 1 ? "; * = kept in the model (lowest training error)" : "");
  out += line;
  return out;
}

}  // namespace mimic::learning
