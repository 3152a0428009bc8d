#include "mimic/latency/stages.hpp"

namespace mimic::latency {

std::optional<size_t> stage_index(const std::string& name) {
  for (size_t i = 0; i < kStageCount; ++i)
    if (name == kStages[i].name) return i;
  return std::nullopt;
}

std::string known_stages() {
  std::string s;
  for (const auto& d : kStages) s += (s.empty() ? "" : ", ") + std::string(d.name);
  return s;
}

Expected<std::vector<bool>> select_stages(const std::vector<std::string>& stages) {
  if (stages.empty()) return fail("stages: empty (known: " + known_stages() + ")");
  std::vector<bool> on(kStageCount, false);
  for (const auto& s : stages) {
    const auto i = stage_index(s);
    if (!i) return fail("stages: unknown stage '" + s + "' (known: " + known_stages() + ")");
    on[*i] = true;
  }
  return on;
}

}  // namespace mimic::latency
