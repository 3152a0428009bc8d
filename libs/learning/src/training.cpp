#include "mimic/learning/training.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include "fit_detail.hpp"
#include "mimic/learning/evaluation.hpp"

namespace mimic::learning {
namespace {

Expected<std::vector<std::string>> resolve_inputs(const Dataset& d, const JointSpec& spec) {
  std::vector<std::string> patterns = spec.inputs;
  if (patterns.empty()) {
    const auto it = std::find_if(d.joint_inputs.begin(), d.joint_inputs.end(),
                                 [&](const JointInputs& ji) { return ji.joint == spec.joint; });
    patterns = it != d.joint_inputs.end() ? it->inputs : d.feature_names;
  }
  std::vector<std::string> out;
  for (const auto& pat : patterns) {
    bool any = false;
    for (const auto& f : d.feature_names) {
      if (f == pat || fnmatch(pat.c_str(), f.c_str(), 0) == 0) {
        any = true;
        if (std::find(out.begin(), out.end(), f) == out.end()) out.push_back(f);
      }
    }
    if (!any)
      return fail("joint '" + spec.joint + "': input '" + pat +
                  "' matches no feature of the dataset");
  }
  return out;
}

}  // namespace

uint64_t joint_seed(uint64_t seed, std::string_view joint) {
  uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a of the name, mixed with the seed
  for (const char c : joint) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  uint64_t s = seed ^ h;
  return detail::Rng::splitmix(s);
}

Expected<std::vector<JointSpec>> resolve_joints(const Dataset& d, const TrainConfig& config) {
  std::vector<JointSpec> specs = config.joints;
  if (specs.empty())
    for (const auto& j : d.joint_names) specs.push_back({j, {}});
  std::vector<JointSpec> out;
  for (const auto& s : specs) {
    if (d.joint_index(s.joint) < 0) return fail("joint '" + s.joint + "' is not in the dataset");
    if (std::any_of(out.begin(), out.end(), [&](const JointSpec& o) { return o.joint == s.joint; }))
      return fail("joint '" + s.joint + "' is listed twice");
    auto inputs = resolve_inputs(d, s);
    if (!inputs) return tl::unexpected(inputs.error());
    out.push_back({s.joint, std::move(*inputs)});
  }
  return out;
}

Expected<JointProblem> make_problem(const Dataset& d, const JointSpec& spec, uint32_t window,
                                    uint32_t stride) {
  if (window < 1 || stride < 1) return fail("window and stride must be >= 1");
  const int j = d.joint_index(spec.joint);
  if (j < 0) return fail("joint '" + spec.joint + "' is not in the dataset");
  if (spec.inputs.empty()) return fail("joint '" + spec.joint + "' has no inputs");
  std::vector<size_t> idx;
  for (const auto& in : spec.inputs) {
    const int f = d.feature_index(in);
    if (f < 0) return fail("joint '" + spec.joint + "': unknown feature '" + in + "'");
    idx.push_back(static_cast<size_t>(f));
  }
  const size_t ni = idx.size();
  const size_t dim = ni * window;
  const JointRange range = d.ranges[static_cast<size_t>(j)];

  // Per motion, the samples whose inputs are all finite (WindowedPredictor skips the others, so
  // windows are taken over these); lags before the motion's first one repeat it.
  JointProblem jp;
  Problem& p = jp.problem;
  p.d = dim;
  std::vector<const Sample*> valid;
  for (const auto& m : d.motions) {
    valid.clear();
    for (const auto& s : m.samples) {
      bool ok = true;
      for (const size_t f : idx) ok = ok && std::isfinite(s.features[f]);
      if (ok) valid.push_back(&s);
    }
    for (size_t s = 0; s < valid.size(); ++s) {
      for (size_t k = 0; k < window; ++k) {
        const size_t lag = k * stride;
        const Sample& src = *valid[s >= lag ? s - lag : 0];
        for (size_t i = 0; i < ni; ++i) p.x.push_back(src.features[idx[i]]);
      }
      const double a = valid[s]->joints[static_cast<size_t>(j)];
      p.y.push_back(2.0 * (a - range.lower) / range.span() - 1.0);
    }
  }
  p.n = p.y.size();
  if (p.n == 0) return fail("joint '" + spec.joint + "': no samples with finite inputs");

  // Input normalisation from the current values (lag 0): mean and standard deviation.
  Normalisation& nm = jp.normalisation;
  nm.input_mean.assign(ni, 0.0);
  nm.input_scale.assign(ni, 0.0);
  for (size_t s = 0; s < p.n; ++s)
    for (size_t i = 0; i < ni; ++i) nm.input_mean[i] += p.x[s * dim + i];
  for (auto& m : nm.input_mean) m /= static_cast<double>(p.n);
  for (size_t s = 0; s < p.n; ++s)
    for (size_t i = 0; i < ni; ++i) {
      const double e = p.x[s * dim + i] - nm.input_mean[i];
      nm.input_scale[i] += e * e;
    }
  for (auto& sc : nm.input_scale) {
    sc = std::sqrt(sc / static_cast<double>(p.n));
    if (!(sc > 1e-9)) sc = 1.0;  // a constant input carries no information; keep it harmless
  }
  for (size_t s = 0; s < p.n; ++s)
    for (size_t k = 0; k < dim; ++k) {
      double& v = p.x[s * dim + k];
      v = (v - nm.input_mean[k % ni]) / nm.input_scale[k % ni];
    }
  nm.output_lower = range.lower;
  nm.output_upper = range.upper;
  return jp;
}

Expected<JointModel> train_joint(const Dataset& train, const JointSpec& spec, Trainer trainer,
                                 const TrainConfig& config) {
  const auto t0 = std::chrono::steady_clock::now();
  JointSpec resolved = spec;
  auto inputs = resolve_inputs(train, spec);
  if (!inputs) return tl::unexpected(inputs.error());
  resolved.inputs = std::move(*inputs);
  auto jp = make_problem(train, resolved, config.window, config.stride);
  if (!jp) return tl::unexpected(jp.error());
  FitOptions fo = config.fit;
  fo.seed = joint_seed(config.fit.seed, spec.joint);
  auto fit_result = fit(trainer, jp->problem, fo);
  if (!fit_result)
    return fail("joint '" + spec.joint + "' (" + std::string(trainer_name(trainer)) +
                "): " + fit_result.error().message);
  JointModel m;
  m.joint = spec.joint;
  m.inputs = resolved.inputs;
  m.window = config.window;
  m.stride = config.stride;
  m.normalisation = jp->normalisation;
  m.hidden = config.fit.hidden;
  m.weights = std::move(fit_result->weights);
  m.trainer = std::string(trainer_name(trainer));
  m.seed = fo.seed;
  m.report.evaluations = fit_result->evaluations;
  m.report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto err = evaluate(m, train);
  if (!err) return tl::unexpected(err.error());
  m.report.train_error_pct = err->mean_error_pct;
  return m;
}

Expected<std::vector<Model>> train(const Dataset& data, const TrainConfig& config,
                                   const ProgressFn& progress) {
  if (auto r = validate(data); !r) return tl::unexpected(r.error());
  if (config.trainers.empty()) return fail("no trainer selected");
  auto specs = resolve_joints(data, config);
  if (!specs) return tl::unexpected(specs.error());
  const size_t nj = specs->size(), nt = config.trainers.size(), tasks = nj * nt;
  std::vector<std::optional<Expected<JointModel>>> results(tasks);
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex progress_mutex;
  size_t done = 0;

  const auto worker = [&] {
    for (size_t t; !failed.load() && (t = next.fetch_add(1)) < tasks;) {
      const JointSpec& spec = (*specs)[t / nt];
      const Trainer trainer = config.trainers[t % nt];
      auto r = train_joint(data, spec, trainer, config);
      if (!r) failed.store(true);
      if (r && progress) {
        std::lock_guard lock(progress_mutex);
        progress(
            {++done, tasks, spec.joint, trainer, r->report.train_error_pct, r->report.seconds});
      }
      results[t] = std::move(r);
    }
  };
  unsigned threads = config.threads ? config.threads : std::thread::hardware_concurrency();
  threads = static_cast<unsigned>(std::clamp<size_t>(threads, 1, std::max<size_t>(tasks, 1)));
  std::vector<std::thread> pool;
  for (unsigned i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();

  std::vector<Model> models(nt);
  for (size_t k = 0; k < nt; ++k) models[k].robot = data.robot;
  for (size_t t = 0; t < tasks; ++t) {
    if (!results[t]) continue;  // skipped after a failure
    if (!*results[t]) return tl::unexpected(results[t]->error());
  }
  for (size_t t = 0; t < tasks; ++t) {
    if (!results[t]) return fail("training stopped early");
    models[t % nt].joints.push_back(std::move(**results[t]));
  }
  return models;
}

}  // namespace mimic::learning
