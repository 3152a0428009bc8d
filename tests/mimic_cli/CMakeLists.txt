# `mimic latency` (tools/mimic/src/latency_*.cpp over tools/mimic/latency) as a real process over
# DDS: hop figures from known stamps, the clock offset against `mimic pong`, the ddsperf baseline,
# `latency compare`, bad input.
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

# mimic_latency (tools/mimic/latency) as units, no processes: summary statistics, hop matching,
# clock-offset arithmetic, the ddsperf parser on real output, compare, the config's checks.
# (mimic_core only for the config checks of latency_config.hpp; nothing starts a participant.)
add_executable(latency_unit_test latency_unit_test.cpp latency_report_unit_test.cpp)
target_include_directories(latency_unit_test PRIVATE ${PROJECT_SOURCE_DIR}/tools/mimic/src)
target_link_libraries(latency_unit_test PRIVATE mimic_latency mimic_core GTest::gtest
  GTest::gtest_main mimic_options)
gtest_discover_tests(latency_unit_test TEST_PREFIX "mimic_cli." PROPERTIES TIMEOUT 60 LABELS unit)

# `mimic monitor` as a real process: bounded memory under load, latency figures from the stamps.
add_executable(monitor_cli_test monitor_test.cpp)
target_link_libraries(monitor_cli_test PRIVATE mimic_test_support nlohmann_json::nlohmann_json mimic_options)
target_compile_definitions(monitor_cli_test PRIVATE MIMIC_CLI_EXE="$<TARGET_FILE:mimic>"
  MONITOR_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(monitor_cli_test mimic)
gtest_discover_tests(monitor_cli_test TEST_PREFIX "mimic_cli." PROPERTIES TIMEOUT 300 LABELS integration)

# The monitor's bounded storage (tools/mimic/src/stage_stats.hpp, decimated_trace.hpp) as units.
add_executable(stage_stats_test stage_stats_test.cpp)
target_include_directories(stage_stats_test PRIVATE ${PROJECT_SOURCE_DIR}/tools/mimic/src
  ${PROJECT_SOURCE_DIR}/tools/mimic/latency/include)
target_link_libraries(stage_stats_test PRIVATE GTest::gtest GTest::gtest_main mimic_options)
gtest_discover_tests(stage_stats_test TEST_PREFIX "mimic_cli." PROPERTIES TIMEOUT 60 LABELS unit)

# Benchmarks print figures and never assert on time; run by hand:
#   build/<b>/tests/mimic_cli/stage_stats_bench
if(MIMIC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(stage_stats_bench stage_stats_bench.cpp)
  target_include_directories(stage_stats_bench PRIVATE ${PROJECT_SOURCE_DIR}/tools/mimic/src
    ${PROJECT_SOURCE_DIR}/tools/mimic/latency/include)
  target_link_libraries(stage_stats_bench PRIVATE benchmark::benchmark mimic_options)
endif()
