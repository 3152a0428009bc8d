#include "mimic/learning/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <system_error>

#include "mimic/plot/plot.hpp"

namespace mimic::learning {
namespace {

using plot::Color;
using plot::LineStyle;
using plot::Plot;

std::string file_name(const std::string& joint) {
  std::string s;
  for (const char c : joint)
    s +=
        (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.') ? c : '_';
  return s.empty() || s[0] == '.' ? "_" + s : s;
}

}  // namespace

Expected<TrainResult> train_and_evaluate(const Dataset& dataset, const HeldoutSpec& heldout,
                                         const TrainConfig& config, const ProgressFn& progress) {
  if (auto r = validate(dataset); !r) return tl::unexpected(r.error());
  auto sp = split(dataset, heldout);
  if (!sp) return tl::unexpected(sp.error());
  TrainResult res;
  res.split = std::move(*sp);
  const Dataset& train_set = res.split.train;
  const Dataset& held_set = res.split.heldout;
  const bool have_heldout = held_set.sample_count() > 0;

  const auto t0 = std::chrono::steady_clock::now();
  auto models = train(train_set, config, progress);
  if (!models) return tl::unexpected(models.error());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.per_trainer = std::move(*models);

  Report& rep = res.report;
  rep.robot = dataset.robot;
  rep.train_motions = train_set.motions.size();
  rep.heldout_motions = held_set.motions.size();
  rep.train_samples = train_set.sample_count();
  rep.heldout_samples = held_set.sample_count();
  for (const auto& m : held_set.motions)
    rep.heldout.push_back(m.name + "#" + std::to_string(m.repetition));
  rep.hidden = config.fit.hidden;
  rep.window = config.window;
  rep.stride = config.stride;
  rep.wall_seconds = wall;
  rep.kernel_isa = std::string(kernel_isa());

  // Held-out errors of every network.
  std::vector<std::vector<JointErrors>> held_err(res.per_trainer.size());
  for (size_t t = 0; t < res.per_trainer.size(); ++t) {
    for (auto& jm : res.per_trainer[t].joints) {
      JointErrors e;
      if (have_heldout) {
        auto r = evaluate(jm, held_set);
        if (!r) return tl::unexpected(r.error());
        e = *r;
        jm.report.heldout_error_pct = e.mean_error_pct;
      }
      held_err[t].push_back(e);
    }
  }

  // Per joint: keep the network with the lowest training error.
  res.model.robot = dataset.robot;
  const size_t nj = res.per_trainer.empty() ? 0 : res.per_trainer.front().joints.size();
  for (size_t j = 0; j < nj; ++j) {
    size_t best = 0;
    for (size_t t = 1; t < res.per_trainer.size(); ++t)
      if (res.per_trainer[t].joints[j].report.train_error_pct <
          res.per_trainer[best].joints[j].report.train_error_pct)
        best = t;
    res.model.joints.push_back(res.per_trainer[best].joints[j]);
    for (size_t t = 0; t < res.per_trainer.size(); ++t) {
      const JointModel& jm = res.per_trainer[t].joints[j];
      const int ji = dataset.joint_index(jm.joint);
      ReportRow row;
      row.joint = jm.joint;
      row.trainer = jm.trainer;
      row.range_rad = dataset.ranges[static_cast<size_t>(ji)].span();
      row.inputs = jm.input_size();
      row.train_samples = train_set.sample_count();
      row.heldout_samples = held_err[t][j].samples;
      row.train_error_pct = jm.report.train_error_pct;
      if (have_heldout) {
        row.heldout_error_pct = held_err[t][j].mean_error_pct;
        row.heldout_max_error_pct = held_err[t][j].max_error_pct;
      }
      row.seconds = jm.report.seconds;
      row.evaluations = jm.report.evaluations;
      row.selected = t == best;
      rep.rows.push_back(row);
    }
  }
  for (const auto& m : res.per_trainer) {
    TrainerSummary s;
    s.trainer = m.joints.empty() ? "" : m.joints.front().trainer;
    s.mean_train_error_pct = m.mean_train_error_pct();
    s.mean_heldout_error_pct = m.mean_heldout_error_pct();
    for (const auto& j : m.joints) s.seconds += j.report.seconds;
    rep.summary.push_back(s);
  }
  return res;
}

Expected<std::vector<std::filesystem::path>> write_joint_plots(const TrainResult& result,
                                                               const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return fail("cannot create '" + dir.string() + "': " + ec.message());
  const bool held = result.split.heldout.sample_count() > 0;
  const Dataset& data = held ? result.split.heldout : result.split.train;
  constexpr double kDeg = 180.0 / M_PI;
  std::vector<std::filesystem::path> written;
  for (const auto& selected : result.model.joints) {
    const int ji = data.joint_index(selected.joint);
    if (ji < 0) return fail("joint '" + selected.joint + "' is not in the dataset");
    const JointRange range = data.ranges[static_cast<size_t>(ji)];
    Plot plot(1000, 420);
    std::string errors;
    JointTrace data_trace;
    for (const auto& m : result.per_trainer) {
      const JointModel* jm = m.find(selected.joint);
      if (!jm) continue;
      JointTrace tr;
      auto e = evaluate(*jm, data, &tr);
      if (!e) return tl::unexpected(e.error());
      for (auto& x : tr.model_rad) x *= kDeg;
      plot.add_series(jm->trainer + " model", tr.time_s, tr.model_rad, {{}, LineStyle::solid, 3});
      char b[64];
      std::snprintf(b, sizeof b, "%s%s %.2f %%", errors.empty() ? "" : ", ", jm->trainer.c_str(),
                    e->mean_error_pct);
      errors += b;
      if (data_trace.time_s.empty()) data_trace = std::move(tr);
    }
    // The data on top of the models (thin black), motion boundaries dotted.
    for (auto& x : data_trace.data_rad) x *= kDeg;
    plot.add_series("robot joint (data)", data_trace.time_s, data_trace.data_rad,
                    {Color{0, 0, 0}, LineStyle::solid, 1});
    for (size_t k = 0; k < data_trace.motion_start_s.size(); ++k)
      plot.add_vline(data_trace.motion_start_s[k], data_trace.motion_labels[k],
                     {{}, LineStyle::dotted, 1});
    plot.add_hline(range.lower * kDeg, "joint limits",
                   {Color{120, 120, 120}, LineStyle::dashed, 1});
    plot.add_hline(range.upper * kDeg, "joint limits",
                   {Color{120, 120, 120}, LineStyle::dashed, 1});
    plot.set_title(selected.joint + (held ? ": held-out motions" : ": training motions") +
                   ", mean error " + errors + " of range")
        .set_x_label("time [s]")
        .set_y_label(selected.joint + " [deg]");
    const auto path = dir / (file_name(selected.joint) + ".png");
    if (auto w = plot.write(path); !w) return tl::unexpected(w.error());
    written.push_back(path);
  }
  return written;
}

}  // namespace mimic::learning
