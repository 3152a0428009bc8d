# safety_filter tests (docs/safety.md).
#   safety_filter_unit_test     the chain without DDS: each stage alone (stages_test), the front
#                               on targets and on modes (filter_*_test), property tests over thousands of
#                               random / NaN / inf / jumping / stale streams, the Kalman filter
#                               against a literal eq. 3 / eq. 5 implementation on recorded motion,
#                               and the lag it adds (printed)
#   safety_filter_process_test  the real process over DDS with a fake robot: stale hold timing,
#                               e-stop latch, deadman, waiting for the robot, activation, rejections
#                               (and the safety_estop tool)
#   safety_filter_bench         Google Benchmark: one filter step for 26 joints (goal < 10 us)
#   safety_filter_latency_bench the process's target -> command latency on both vendors (prints)
set_property(DIRECTORY PROPERTY LABELS safety_filter)

add_executable(safety_filter_unit_test stages_test.cpp filter_targets_test.cpp filter_modes_test.cpp
  property_test.cpp kalman_test.cpp)
target_link_libraries(safety_filter_unit_test PRIVATE mimic_safety_filter mimic_motion mimic_test_support mimic_options)
gtest_discover_tests(safety_filter_unit_test TEST_PREFIX "safety_filter." PROPERTIES TIMEOUT 300 LABELS unit)

add_executable(safety_filter_process_test process_test.cpp)
target_link_libraries(safety_filter_process_test PRIVATE mimic_safety_filter mimic_test_support mimic_options)
target_compile_definitions(safety_filter_process_test PRIVATE SAFETY_FILTER_EXE="$<TARGET_FILE:safety_filter>"
                                                               SAFETY_ESTOP_EXE="$<TARGET_FILE:safety_estop>")
add_dependencies(safety_filter_process_test safety_filter safety_estop)
gtest_discover_tests(safety_filter_process_test TEST_PREFIX "safety_filter." PROPERTIES TIMEOUT 120 LABELS integration)

if(MIMIC_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(safety_filter_bench safety_filter_bench.cpp)
    target_link_libraries(safety_filter_bench PRIVATE mimic_safety_filter mimic_motion benchmark::benchmark mimic_options)
    add_test(NAME safety_filter_bench_smoke COMMAND safety_filter_bench --benchmark_min_time=0.05)
    # a benchmark that reports an error (SkipWithError: it measured the wrong path) fails the smoke
    set_tests_properties(safety_filter_bench_smoke PROPERTIES TIMEOUT 120 LABELS bench
                         FAIL_REGULAR_EXPRESSION "ERROR OCCURRED")
  endif()
endif()

# The process's hop latency (target -> command) on both vendors; prints figures, asserts nothing.
add_executable(safety_filter_latency_bench latency_bench.cpp)
target_link_libraries(safety_filter_latency_bench PRIVATE mimic_robot_model mimic_test_support mimic_options)
target_compile_definitions(safety_filter_latency_bench PRIVATE SAFETY_FILTER_EXE="$<TARGET_FILE:safety_filter>")
add_dependencies(safety_filter_latency_bench safety_filter)
add_test(NAME safety_filter_latency_bench_smoke COMMAND safety_filter_latency_bench 100 120)
set_tests_properties(safety_filter_latency_bench_smoke PROPERTIES TIMEOUT 120 LABELS bench)
