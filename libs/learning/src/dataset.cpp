#include "mimic/learning/dataset.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <unordered_map>
#include <unordered_set>

namespace mimic::learning {
namespace {

Expected<void> check_names(const std::vector<std::string>& names, const char* what) {
  std::unordered_set<std::string_view> seen;
  for (const auto& n : names) {
    if (n.empty()) return fail(std::string("empty name in ") + what);
    if (!seen.insert(n).second) return fail(std::string("duplicate name '") + n + "' in " + what);
  }
  return {};
}

std::string motion_label(const Motion& m) { return m.name + "#" + std::to_string(m.repetition); }

}  // namespace

size_t Dataset::sample_count() const {
  size_t n = 0;
  for (const auto& m : motions) n += m.samples.size();
  return n;
}

int Dataset::feature_index(std::string_view name) const {
  const auto it = std::find(feature_names.begin(), feature_names.end(), name);
  return it == feature_names.end() ? -1 : static_cast<int>(it - feature_names.begin());
}

int Dataset::joint_index(std::string_view name) const {
  const auto it = std::find(joint_names.begin(), joint_names.end(), name);
  return it == joint_names.end() ? -1 : static_cast<int>(it - joint_names.begin());
}

Expected<void> validate(const Dataset& d) {
  if (d.version != kDatasetVersion)
    return fail("dataset version " + std::to_string(d.version) + ", expected " +
                std::to_string(kDatasetVersion));
  if (d.feature_names.empty()) return fail("dataset has no feature names");
  if (d.joint_names.empty()) return fail("dataset has no joint names");
  if (auto r = check_names(d.feature_names, "feature_names"); !r) return r;
  if (auto r = check_names(d.joint_names, "joint_names"); !r) return r;
  if (d.ranges.size() != d.joint_names.size())
    return fail("dataset has " + std::to_string(d.ranges.size()) + " joint ranges for " +
                std::to_string(d.joint_names.size()) + " joints");
  for (size_t j = 0; j < d.ranges.size(); ++j) {
    const auto& r = d.ranges[j];
    if (!std::isfinite(r.lower) || !std::isfinite(r.upper) || !(r.lower < r.upper))
      return fail("joint '" + d.joint_names[j] + "': range [" + std::to_string(r.lower) + ", " +
                  std::to_string(r.upper) + "] is not a finite interval with lower < upper");
  }
  if (!std::isfinite(d.rate_hz) || d.rate_hz < 0.0) return fail("dataset rate_hz is not >= 0");
  for (const auto& m : d.motions) {
    if (m.name.empty()) return fail("a motion has an empty name");
    for (size_t s = 0; s < m.samples.size(); ++s) {
      const auto& smp = m.samples[s];
      const auto where = [&] {
        return "motion " + motion_label(m) + " sample " + std::to_string(s);
      };
      if (smp.features.size() != d.feature_names.size())
        return fail(where() + ": " + std::to_string(smp.features.size()) + " features, expected " +
                    std::to_string(d.feature_names.size()));
      if (smp.joints.size() != d.joint_names.size())
        return fail(where() + ": " + std::to_string(smp.joints.size()) +
                    " joint values, expected " + std::to_string(d.joint_names.size()));
      for (size_t j = 0; j < smp.joints.size(); ++j)
        if (!std::isfinite(smp.joints[j]))
          return fail(where() + ": joint '" + d.joint_names[j] + "' is not finite");
      // Features may be NaN (a sensor dropout); such samples are skipped where they are used.
      if (s > 0 && smp.stamp_ns < m.samples[s - 1].stamp_ns)
        return fail(where() + ": stamp goes backwards");
    }
  }
  std::unordered_set<std::string_view> hinted;
  for (const auto& ji : d.joint_inputs) {
    if (d.joint_index(ji.joint) < 0)
      return fail("joint_inputs names unknown joint '" + ji.joint + "'");
    if (!hinted.insert(ji.joint).second)
      return fail("joint_inputs lists joint '" + ji.joint + "' twice");
    if (ji.inputs.empty()) return fail("joint_inputs of '" + ji.joint + "' is empty");
    for (const auto& in : ji.inputs)
      if (d.feature_index(in) < 0)
        return fail("joint_inputs of '" + ji.joint + "' names unknown feature '" + in + "'");
  }
  return {};
}

Expected<Dataset> merge(std::span<const Dataset> datasets) {
  if (datasets.empty()) return fail("no datasets to merge");
  for (size_t i = 0; i < datasets.size(); ++i)
    if (auto r = validate(datasets[i]); !r)
      return fail("dataset " + std::to_string(i + 1) + ": " + r.error().message);
  Dataset out = datasets.front();
  for (size_t i = 1; i < datasets.size(); ++i) {
    const Dataset& d = datasets[i];
    const std::string which = "dataset " + std::to_string(i + 1);
    if (d.robot != out.robot)
      return fail(which + " is for robot '" + d.robot + "', the first for '" + out.robot + "'");
    const auto same_set = [](const std::vector<std::string>& a, const std::vector<std::string>& b) {
      return std::set<std::string>(a.begin(), a.end()) == std::set<std::string>(b.begin(), b.end());
    };
    if (!same_set(d.feature_names, out.feature_names))
      return fail(which + " has different feature names than the first");
    if (!same_set(d.joint_names, out.joint_names))
      return fail(which + " has different joint names than the first");
    if (d.rate_hz > 0.0 && out.rate_hz > 0.0 && std::abs(d.rate_hz - out.rate_hz) > 1e-9)
      return fail(which + " was logged at " + std::to_string(d.rate_hz) + " Hz, the first at " +
                  std::to_string(out.rate_hz) + " Hz");
    std::vector<size_t> fmap(out.feature_names.size()), jmap(out.joint_names.size());
    for (size_t f = 0; f < fmap.size(); ++f)
      fmap[f] = static_cast<size_t>(d.feature_index(out.feature_names[f]));
    for (size_t j = 0; j < jmap.size(); ++j) {
      jmap[j] = static_cast<size_t>(d.joint_index(out.joint_names[j]));
      const auto& a = out.ranges[j];
      const auto& b = d.ranges[jmap[j]];
      if (std::abs(a.lower - b.lower) > 1e-9 || std::abs(a.upper - b.upper) > 1e-9)
        return fail(which + ": joint '" + out.joint_names[j] + "' has a different range");
    }
    for (const auto& m : d.motions) {
      Motion mm{m.name, m.repetition, {}};
      mm.samples.reserve(m.samples.size());
      for (const auto& s : m.samples) {
        Sample ss{s.stamp_ns, std::vector<double>(fmap.size()), std::vector<double>(jmap.size())};
        for (size_t f = 0; f < fmap.size(); ++f) ss.features[f] = s.features[fmap[f]];
        for (size_t j = 0; j < jmap.size(); ++j) ss.joints[j] = s.joints[jmap[j]];
        mm.samples.push_back(std::move(ss));
      }
      out.motions.push_back(std::move(mm));
    }
    for (const auto& ji : d.joint_inputs) {
      const auto it = std::find_if(out.joint_inputs.begin(), out.joint_inputs.end(),
                                   [&](const JointInputs& x) { return x.joint == ji.joint; });
      if (it == out.joint_inputs.end()) {
        out.joint_inputs.push_back(ji);
      } else if (it->inputs != ji.inputs) {
        return fail(which + ": joint_inputs of '" + ji.joint + "' differ from an earlier dataset");
      }
    }
    if (out.rate_hz <= 0.0) out.rate_hz = d.rate_hz;
  }
  return out;
}

Expected<Split> split(const Dataset& d, const HeldoutSpec& spec) {
  if (!(spec.repetition_fraction >= 0.0 && spec.repetition_fraction < 1.0))
    return fail("held-out fraction " + std::to_string(spec.repetition_fraction) +
                " is not in [0, 1)");
  std::vector<bool> held(d.motions.size(), false);
  if (!spec.motions.empty()) {
    for (const auto& sel : spec.motions) {
      std::string name = sel;
      std::optional<uint32_t> rep;
      if (const auto hash = sel.rfind('#'); hash != std::string::npos) {
        name = sel.substr(0, hash);
        uint32_t r = 0;
        const auto* b = sel.data() + hash + 1;
        const auto* e = sel.data() + sel.size();
        const auto res = std::from_chars(b, e, r);
        if (res.ec != std::errc() || res.ptr != e || b == e)
          return fail("held-out motion '" + sel + "': expected NAME or NAME#REPETITION");
        rep = r;
      }
      bool found = false;
      for (size_t i = 0; i < d.motions.size(); ++i) {
        if (d.motions[i].name == name && (!rep || d.motions[i].repetition == *rep)) {
          held[i] = true;
          found = true;
        }
      }
      if (!found) return fail("held-out motion '" + sel + "' is not in the dataset");
    }
  } else if (spec.repetition_fraction > 0.0) {
    std::map<std::string, std::vector<uint32_t>> reps;
    for (const auto& m : d.motions) reps[m.name].push_back(m.repetition);
    for (auto& [name, r] : reps) {
      std::sort(r.begin(), r.end());
      r.erase(std::unique(r.begin(), r.end()), r.end());
      const size_t n = r.size();
      if (n < 2) continue;
      size_t k =
          static_cast<size_t>(std::lround(spec.repetition_fraction * static_cast<double>(n)));
      k = std::clamp<size_t>(k, 1, n - 1);
      const std::set<uint32_t> last(r.end() - static_cast<std::ptrdiff_t>(k), r.end());
      for (size_t i = 0; i < d.motions.size(); ++i)
        if (d.motions[i].name == name && last.count(d.motions[i].repetition)) held[i] = true;
    }
  }
  Split out;
  out.train = d;
  out.train.motions.clear();
  out.heldout = out.train;
  for (size_t i = 0; i < d.motions.size(); ++i)
    (held[i] ? out.heldout : out.train).motions.push_back(d.motions[i]);
  if (out.train.sample_count() == 0)
    return fail("no training samples left after the held-out split");
  return out;
}

}  // namespace mimic::learning
