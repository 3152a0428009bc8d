# ros2_gateway: conversions + mapping file in-process (unit), and the gateway as a real process
# between mimic topics and ROS 2 topics (process_test.cpp).
add_executable(ros2_gateway_unit_test unit_test.cpp)
target_link_libraries(ros2_gateway_unit_test PRIVATE mimic_ros2_gateway GTest::gtest_main mimic_options)
gtest_discover_tests(ros2_gateway_unit_test TEST_PREFIX "ros2_gateway." PROPERTIES TIMEOUT 60 LABELS unit)

add_executable(ros2_gateway_test process_test.cpp)
target_link_libraries(ros2_gateway_test PRIVATE mimic_ros2 mimic_test_support mimic_options)
target_compile_definitions(ros2_gateway_test PRIVATE ROS2_GATEWAY_EXE="$<TARGET_FILE:ros2_gateway>"
  ROS2_GATEWAY_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(ros2_gateway_test ros2_gateway)
gtest_discover_tests(ros2_gateway_test TEST_PREFIX "ros2_gateway." PROPERTIES TIMEOUT 120 LABELS integration)
