# ROS 2 wire compatibility (docs/recording.md, "ROS 2 topics"), ctest label `ros2`:
#   ros2_wire_dump  mimic's CDR of every ROS 2 message type (msg::Ros2Messages), a few cases each,
#                   as JSON lines; --decode decodes CDR given as hex (wire_dump.cpp)
#   ros2_wire_test  runs foxglove/check.mjs against it: Foxglove's @foxglove/rosmsg2-serialization
#                   writes byte for byte what mimic writes, each side decodes the other's bytes to
#                   the same values, and mimic's ros2msg definition text parses (@foxglove/rosmsg)
#                   to @foxglove/rosmsg-msgs-common's definitions; the npm packages pinned by
#                   foxglove/package-lock.json, installed with `npm ci` into this build dir at test
#                   time (as tests/record does)
#   ros2_unit_test  libs/ros2 in-process: ROS 2 names -> DDS topics, time, joint-name maps
add_executable(ros2_unit_test names_test.cpp)
target_link_libraries(ros2_unit_test PRIVATE mimic_ros2 GTest::gtest_main mimic_options)
gtest_discover_tests(ros2_unit_test TEST_PREFIX "ros2." PROPERTIES TIMEOUT 30 LABELS unit)

if(NOT TARGET mimic_record_core)  # libs/record not built: its CDR helpers are used
  return()
endif()
add_executable(ros2_wire_dump wire_dump.cpp)
target_link_libraries(ros2_wire_dump PRIVATE mimic_record_core mimic_options)

find_program(MIMIC_NODE_EXE node)
find_program(MIMIC_NPM_EXE npm)
if(NOT MIMIC_NODE_EXE OR NOT MIMIC_NPM_EXE)
  # scripts/deps.sh installs Node.js + npm; without them the check cannot run (not a skip: absent)
  message(WARNING "tests/ros2: node / npm not found, ros2_wire_test is not built")
  return()
endif()
add_executable(ros2_wire_test wire_test.cpp)
target_link_libraries(ros2_wire_test PRIVATE mimic_record_core mimic_test_support mimic_options)
target_compile_definitions(ros2_wire_test PRIVATE
  WIRE_DUMP_EXE="$<TARGET_FILE:ros2_wire_dump>"
  ROS2_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  CHECK_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/foxglove/check.mjs"
  NODE_EXE="${MIMIC_NODE_EXE}"
  NPM_EXE="${MIMIC_NPM_EXE}")
add_dependencies(ros2_wire_test ros2_wire_dump)
# the pinned Foxglove packages: `npm ci` installs exactly what the lock names
configure_file(foxglove/package.json ${CMAKE_CURRENT_BINARY_DIR}/node/package.json COPYONLY)
configure_file(foxglove/package-lock.json ${CMAKE_CURRENT_BINARY_DIR}/node/package-lock.json COPYONLY)
gtest_discover_tests(ros2_wire_test TEST_PREFIX "ros2." PROPERTIES TIMEOUT 300 LABELS ros2)
