# headset_gateway tests: logic units, the real OpenHMD library in-process, and the gateway as a
# real process observed through a probe participant (OpenHMD null headset, UDP stream, sender).
add_executable(headset_gateway_unit_test unit_test.cpp openhmd_test.cpp)
target_link_libraries(headset_gateway_unit_test PRIVATE mimic_headset_gateway mimic_test_support mimic_options)
gtest_discover_tests(headset_gateway_unit_test TEST_PREFIX "headset_gateway." PROPERTIES TIMEOUT 30 LABELS unit)

add_executable(headset_gateway_test process_test.cpp)
target_link_libraries(headset_gateway_test PRIVATE mimic_headset_gateway mimic_test_support mimic_options)
target_compile_definitions(headset_gateway_test PRIVATE
  HEADSET_GATEWAY_EXE="$<TARGET_FILE:headset_gateway>"
  HEADSET_UDP_SEND_EXE="$<TARGET_FILE:headset_udp_send>"
  MIMIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(headset_gateway_test headset_gateway headset_udp_send)
gtest_discover_tests(headset_gateway_test TEST_PREFIX "headset_gateway." PROPERTIES TIMEOUT 90 LABELS integration)

# The datagram parser takes bytes from the network: libFuzzer target (preset fuzz).
if(COMMAND mimic_fuzz_target)
  mimic_fuzz_target(fuzz_headset_datagram SOURCES fuzz_datagram.cpp LIBS mimic_headset_gateway)
endif()
