#pragma once
// The operator's e-stop actions in process tests, through the shipped tool (safety_estop): engage,
// reset, enable. Every safety_filter and robot_adapter starts disabled, so a test that wants the
// robot to move enables it the way an operator does.
#include <chrono>
#include <string>
#include <vector>

#include "process.hpp"
#include "test_env.hpp"

namespace mimic::test {

struct ToolResult {
  int exit_code = -1;  // -1: did not exit in time
  std::string output;
  bool ok() const { return exit_code == 0; }
};

// Runs `safety_estop --set action=<action>` on the test's domain and topic namespace and waits for
// it; confirm: who must confirm, "[safety_filter]", "[robot_adapter]" or both.
inline ToolResult estop_tool(const std::string& tool_exe, int domain, const std::string& action,
                             const std::string& confirm = "[safety_filter,robot_adapter]",
                             const std::string& ns = topic_namespace()) {
  Process tool(node_args(tool_exe, "auto", domain, ns,
                         {"--set", "action=" + action, "--set", "confirm=" + confirm, "--set",
                          "source=test_operator", "--set", "wait_s=30"}),
               {}, true);
  ToolResult r;
  const auto code = tool.wait(std::chrono::milliseconds(60000));
  r.exit_code = code ? *code : -1;
  tool.drain();
  r.output = tool.output();
  return r;
}

}  // namespace mimic::test
