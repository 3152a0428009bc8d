# robot_adapter tests: the command logic and both backends in-process (URDF -> MJCF for every
# robot, tracking, limits, camera rendering, speech), and the adapter as a real process over DDS
# (commands in -> joint_state, e-stop without a safety filter, a killed command writer, speech
# files, camera frames). Domains 80..89.
add_executable(robot_adapter_unit_test logic_test.cpp mujoco_test.cpp speech_test.cpp)
target_link_libraries(robot_adapter_unit_test PRIVATE mimic_robot_adapter mimic_test_support mimic_options)
# Camera tests load Mesa's GL stack, whose drivers are dlclose'd before LeakSanitizer runs: their
# allocations cannot be symbolised, so tests/lsan.supp cannot name them. Leak checking is off for
# those tests only (ASan's other checks stay on); everything else keeps it.
set(MIMIC_GL_TEST_ENV "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:new_delete_type_mismatch=0")
gtest_discover_tests(robot_adapter_unit_test TEST_PREFIX "robot_adapter." TEST_FILTER "-Camera.*"
  PROPERTIES TIMEOUT 120 LABELS unit)
gtest_discover_tests(robot_adapter_unit_test TEST_PREFIX "robot_adapter." TEST_FILTER "Camera.*"
  PROPERTIES TIMEOUT 120 LABELS unit ENVIRONMENT "${MIMIC_GL_TEST_ENV}")

# A stand-in for the safety filter: publishes robot/joint_command until it is killed.
add_executable(robot_adapter_command_writer command_writer.cpp)
target_link_libraries(robot_adapter_command_writer PRIVATE mimic_robot_model mimic_core mimic_options)

add_executable(robot_adapter_test process_test.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(robot_adapter_test PRIVATE mimic_robot_model mimic_test_support nlohmann_json::nlohmann_json
  mimic_options)
# `mimic monitor` is the oracle of the last-line-of-defence test (finite differences of joint_state)
target_compile_definitions(robot_adapter_test PRIVATE
  ROBOT_ADAPTER_EXE="$<TARGET_FILE:robot_adapter>"
  COMMAND_WRITER_EXE="$<TARGET_FILE:robot_adapter_command_writer>"
  MIMIC_CLI_EXE="$<TARGET_FILE:mimic>"
  ROBOT_ADAPTER_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(robot_adapter_test robot_adapter robot_adapter_command_writer mimic)
gtest_discover_tests(robot_adapter_test TEST_PREFIX "robot_adapter." TEST_FILTER "-Camera.*"
  PROPERTIES TIMEOUT 120 LABELS integration)
gtest_discover_tests(robot_adapter_test TEST_PREFIX "robot_adapter." TEST_FILTER "Camera.*"
  PROPERTIES TIMEOUT 120 LABELS integration ENVIRONMENT "${MIMIC_GL_TEST_ENV}")

# Loop jitter and MuJoCo step / render times: prints figures, not a ctest test.
if(MIMIC_BUILD_BENCH)
  add_executable(adapter_loop_bench adapter_loop_bench.cpp)
  target_link_libraries(adapter_loop_bench PRIVATE mimic_robot_adapter mimic_options)
endif()

# The ros2 backend against ros2_control_sim, real processes over DDS (ros2_test.cpp).
add_executable(robot_adapter_ros2_test ros2_test.cpp)
target_link_libraries(robot_adapter_ros2_test PRIVATE mimic_robot_model mimic_ros2 mimic_test_support
  mimic_options)
target_compile_definitions(robot_adapter_ros2_test PRIVATE
  ROBOT_ADAPTER_EXE="$<TARGET_FILE:robot_adapter>"
  ROS2_CONTROL_SIM_EXE="$<TARGET_FILE:ros2_control_sim>")
add_dependencies(robot_adapter_ros2_test robot_adapter ros2_control_sim)
gtest_discover_tests(robot_adapter_ros2_test TEST_PREFIX "robot_adapter." PROPERTIES TIMEOUT 120
  LABELS integration)
