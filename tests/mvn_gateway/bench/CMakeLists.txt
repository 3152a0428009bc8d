# mvn_gateway benchmarks: they print figures and never assert on time (docs/operator_input.md).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(mvn_gateway_bench decode_bench.cpp)
  target_link_libraries(mvn_gateway_bench PRIVATE mimic_mvn_gateway_node mimic_motion benchmark::benchmark mimic_options)
  target_include_directories(mvn_gateway_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)  # domain.hpp
  add_test(NAME mvn_gateway_bench_smoke COMMAND mvn_gateway_bench --benchmark_min_time=0.05)
  set_tests_properties(mvn_gateway_bench_smoke PROPERTIES TIMEOUT 120 LABELS bench
                       FAIL_REGULAR_EXPRESSION "ERROR OCCURRED")
endif()

add_executable(mvn_sustained_bench sustained_bench.cpp)
target_include_directories(mvn_sustained_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(mvn_sustained_bench PRIVATE mimic_test_support mimic_options)
target_compile_definitions(mvn_sustained_bench PRIVATE
  MVN_GATEWAY_EXE="$<TARGET_FILE:mvn_gateway>" MVN_REPLAY_EXE="$<TARGET_FILE:mimic_replay>")
add_dependencies(mvn_sustained_bench mvn_gateway mimic_replay)
# smoke: 2 s at 240 Hz; exit 0 = the run completed, whatever the figures
add_test(NAME mvn_sustained_bench_smoke COMMAND mvn_sustained_bench --speed 2 --frames 480)
set_tests_properties(mvn_sustained_bench_smoke PROPERTIES TIMEOUT 120 LABELS bench RUN_SERIAL TRUE)
