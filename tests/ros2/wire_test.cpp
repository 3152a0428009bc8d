// mimic's ROS 2 CDR against Foxglove's ROS 2 libraries, one test per ROS 2 message type
// (msg::Ros2Messages): foxglove/check.mjs runs ros2_wire_dump and checks, for each of the type's
// cases, that @foxglove/rosmsg2-serialization's MessageWriter (definitions from
// @foxglove/rosmsg-msgs-common, ROS 2 Humble) writes mimic's bytes exactly, that its MessageReader
// decodes mimic's bytes to the values and that mimic decodes Foxglove's bytes to them (the graph
// types msgs-common lacks, rmw_dds_common's, from check.mjs's own ROS 2 definitions), and that
// mimic's ros2msg definition text (the MCAP schema mimic_record writes) parses with
// @foxglove/rosmsg to msgs-common's fields. The npm packages are pinned by
// foxglove/package-lock.json and installed with `npm ci` into the build dir.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mimic/msg/reflect.hpp"
#include "npm_packages.hpp"

namespace {

using mimic::test::run_capture;

// `npm ci` of the pinned packages into ROS2_TEST_DIR/node (tests/support/npm_packages.hpp).
std::string install_packages() {
  std::string modules(ROS2_TEST_DIR);
  modules.append("/node");
  return mimic::test::npm_ci(modules, NPM_EXE);
}

std::vector<std::string> lines_starting(const std::string& out, const std::string& prefix) {
  std::vector<std::string> v;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) == 0) v.push_back(line);
  }
  return v;
}

template <class L>
struct GtestTypes;
template <class... Ts>
struct GtestTypes<mimic::msg::TypeList<Ts...>> {
  using type = ::testing::Types<Ts...>;
};

template <class T>
class Ros2Wire : public ::testing::Test {};
// ctest names: ros2.Ros2Wire.<test><sensor_msgs::msg::dds_::JointState_> (gtest_discover_tests
// puts the type in; it does not understand a name generator)
TYPED_TEST_SUITE(Ros2Wire, GtestTypes<mimic::msg::Ros2Messages>::type);

constexpr int kCases = 6;  // wire_dump.cpp: default, empty, three seeds, edge

TYPED_TEST(Ros2Wire, BytesValuesAndDefinitionMatchFoxglove) {
  const std::string type = mimic::msg::TypeName<TypeParam>::value;
  const std::string error = install_packages();
  ASSERT_TRUE(error.empty()) << error;
  int code = 0;
  const std::string out =
      run_capture(std::string("'") + NODE_EXE + "' '" + CHECK_SCRIPT + "' '" + ROS2_TEST_DIR +
                      "/node' '" + WIRE_DUMP_EXE + "' '" + type + "' 2>&1",
                  code);
  for (const auto& note : lines_starting(out, "note ")) std::printf("%s\n", note.c_str());
  EXPECT_EQ(code, 0) << out;
  ASSERT_EQ(lines_starting(out, "cases " + type + " ").size(), 1u)
      << "no cases for " << type << "\n"
      << out;
  EXPECT_EQ(lines_starting(out, "cases " + type + " ")[0],
            "cases " + type + " " + std::to_string(kCases));
  // "<check> <type> <case> FAIL <what>": the type, the case, the field and the bytes differing
  for (const char* check : {"bytes", "fox_reads", "mimic_reads", "definition"}) {
    const std::string prefix = std::string(check) + " " + type + " ";
    int ok = 0;
    for (const auto& line : lines_starting(out, prefix)) {
      if (line.size() > 3 && line.compare(line.size() - 3, 3, " ok") == 0)
        ++ok;
      else
        ADD_FAILURE() << line;
    }
    const int want = std::string(check) == "definition" ? 1 : kCases;
    EXPECT_EQ(ok, want) << check << " checks passed for " << type;
  }
  EXPECT_EQ(lines_starting(out, "checked 1 types, " + std::to_string(kCases) + " cases, 0 failures")
                .size(),
            1u);
}

}  // namespace
