#include "mimic/learning/model.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_set>

namespace mimic::learning {

const JointModel* Model::find(std::string_view joint) const {
  const auto it = std::find_if(joints.begin(), joints.end(),
                               [&](const JointModel& j) { return j.joint == joint; });
  return it == joints.end() ? nullptr : &*it;
}

double Model::mean_train_error_pct() const {
  if (joints.empty()) return 0.0;
  double s = 0.0;
  for (const auto& j : joints) s += j.report.train_error_pct;
  return s / static_cast<double>(joints.size());
}

std::optional<double> Model::mean_heldout_error_pct() const {
  double s = 0.0;
  size_t n = 0;
  for (const auto& j : joints)
    if (j.report.heldout_error_pct) {
      s += *j.report.heldout_error_pct;
      ++n;
    }
  if (n == 0) return std::nullopt;
  return s / static_cast<double>(n);
}

Expected<void> validate(const JointModel& m) {
  const std::string who = "joint model '" + m.joint + "'";
  if (m.joint.empty()) return fail("a joint model has an empty joint name");
  if (m.inputs.empty()) return fail(who + " has no inputs");
  std::unordered_set<std::string_view> seen;
  for (const auto& in : m.inputs) {
    if (in.empty()) return fail(who + " has an empty input name");
    if (!seen.insert(in).second) return fail(who + " lists input '" + in + "' twice");
  }
  if (m.window < 1) return fail(who + ": window must be >= 1");
  if (m.stride < 1) return fail(who + ": stride must be >= 1");
  if (m.window > 10000 || m.stride > 10000 || m.history() > 100000 ||
      m.history() * m.inputs.size() > 1'000'000)
    return fail(who + ": window x stride x inputs too large (history buffer over 1e6 values)");
  if (m.hidden < 1) return fail(who + ": hidden must be >= 1");
  if (m.hidden > 10000) return fail(who + ": hidden too large");
  if (m.activation != "tanh")
    return fail(who + ": activation '" + m.activation + "' is not supported (only tanh)");
  const auto& n = m.normalisation;
  if (n.input_mean.size() != m.inputs.size() || n.input_scale.size() != m.inputs.size())
    return fail(who + ": normalisation has " + std::to_string(n.input_mean.size()) + " means and " +
                std::to_string(n.input_scale.size()) + " scales for " +
                std::to_string(m.inputs.size()) + " inputs");
  for (size_t i = 0; i < m.inputs.size(); ++i) {
    if (!std::isfinite(n.input_mean[i])) return fail(who + ": input mean is not finite");
    if (!std::isfinite(n.input_scale[i]) || !(n.input_scale[i] > 0.0))
      return fail(who + ": input scale of '" + m.inputs[i] + "' is not > 0");
  }
  if (!std::isfinite(n.output_lower) || !std::isfinite(n.output_upper) ||
      !(n.output_lower < n.output_upper))
    return fail(who + ": output range is not a finite interval with lower < upper");
  const size_t expected = weight_count(m.input_size(), m.hidden);
  if (m.weights.size() != expected)
    return fail(who + ": " + std::to_string(m.weights.size()) + " weights, expected " +
                std::to_string(expected) + " for " + std::to_string(m.input_size()) +
                " net inputs (" + std::to_string(m.inputs.size()) + " inputs x window " +
                std::to_string(m.window) + ") and " + std::to_string(m.hidden) + " hidden units");
  for (const double w : m.weights)
    if (!std::isfinite(w)) return fail(who + ": a weight is not finite");
  return {};
}

Expected<void> validate(const Model& model) {
  if (model.version != kModelVersion)
    return fail("model version " + std::to_string(model.version) + ", expected " +
                std::to_string(kModelVersion));
  std::unordered_set<std::string_view> seen;
  for (const auto& j : model.joints) {
    if (auto r = validate(j); !r) return r;
    if (!seen.insert(j.joint).second) return fail("model has joint '" + j.joint + "' twice");
  }
  return {};
}

}  // namespace mimic::learning
