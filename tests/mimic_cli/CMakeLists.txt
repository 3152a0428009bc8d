# `mimic latency` (tools/mimic/src/latency.cpp) as a real process over DDS: hop figures from known
# stamps, the clock offset against `mimic pong`, the ddsperf baseline, `latency compare`, bad input.
find_package(nlohmann_json 3 REQUIRED)
find_program(MIMIC_DDSPERF_EXE ddsperf)
if(NOT MIMIC_DDSPERF_EXE)
  set(MIMIC_DDSPERF_EXE "")
endif()
add_executable(latency_cli_test latency_test.cpp)
target_link_libraries(latency_cli_test PRIVATE mimic_test_support nlohmann_json::nlohmann_json mimic_options)
target_compile_definitions(latency_cli_test PRIVATE MIMIC_CLI_EXE="$<TARGET_FILE:mimic>"
  DDSPERF_EXE="${MIMIC_DDSPERF_EXE}" LATENCY_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(latency_cli_test mimic)
gtest_discover_tests(latency_cli_test TEST_PREFIX "mimic_cli." PROPERTIES TIMEOUT 60 LABELS integration)
