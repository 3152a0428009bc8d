#pragma once
// The stages `mimic latency` attaches to, in path order (docs/latency.md, "Per-hop latency"), and
// the check of a configured stage list. No DDS.
#include <cstddef>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::latency {

struct StageDef {
  const char* name;
  const char* path;   // "control" | "video"
  const char* label;  // what the stage's stamp is
};
inline constexpr StageDef kStages[] = {
    {"body_pose", "control", "mvn_gateway publish"},
    {"joint_target", "control", "retargeter publish"},
    {"joint_command", "control", "safety_filter publish"},
    {"joint_state", "control", "robot_adapter publish"},
    {"camera", "video", "camera publish"},
    {"stereo_view", "video", "video_splitter publish"},
    {"presented", "video", "viewer presented"},
};
inline constexpr size_t kStageCount = std::size(kStages);

// Index of the stage called `name` in kStages.
std::optional<size_t> stage_index(const std::string& name);
// "body_pose, joint_target, ..."
std::string known_stages();
// Which of kStages the list `stages` (config key `stages`) turns on; an empty list or an unknown
// name is an error naming the key and the known stages.
Expected<std::vector<bool>> select_stages(const std::vector<std::string>& stages);

}  // namespace mimic::latency
