# Latency / delivery benchmarks (docs/latency.md). They print figures and never assert on time.
#
#   fast_native_pingpong  the Fast DDS baseline: a ping-pong written directly against the Fast DDS
#                         API (no facade) with the facade's Fast transport and QoS settings
#   facade_stream         one-way sender/receiver over the facade (300 KB at 30 Hz delivery)
#   latency_bench.sh      the facade driver: round trips facade vs vendors, delivery; prints tables
#   pipeline_bench.sh     the control path (main job and variants) per hop and end to end, beside a
#                         raw DDS one-way of each vendor (needs mimic_executables too)
#   lib.sh                what both drivers share (processes, domains, parsers)
#
# Build: ninja -C <build> bench_tools      Run: tests/bench/latency_bench.sh <build> [--quick]
#
# Paths use CMAKE_CURRENT_LIST_DIR and the binaries go to <build>/tests/bench, so this file works
# both through add_subdirectory(bench) and when include()d from elsewhere.

if(DEFINED MIMIC_BUILD_BENCH AND NOT MIMIC_BUILD_BENCH)
  return()
endif()

add_executable(fast_native_pingpong ${CMAKE_CURRENT_LIST_DIR}/fast_native_pingpong.cpp)
# mimic_msgs provides the fastddsgen-generated mimic::msg::Probe and ProbePubSubType.
target_link_libraries(fast_native_pingpong PRIVATE mimic_msgs fastrtps mimic_options Threads::Threads)

add_executable(facade_stream ${CMAKE_CURRENT_LIST_DIR}/facade_stream.cpp)
target_link_libraries(facade_stream PRIVATE mimic_core mimic_options)

set_target_properties(fast_native_pingpong facade_stream PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bench)

# Everything the driver runs (the `mimic` CLI provides the facade ping/pong).
add_custom_target(bench_tools DEPENDS mimic fast_native_pingpong facade_stream)

# Smoke run of the driver in quick mode: checks only that it completes (exit 0), never a figure.
# Needs `ninja bench_tools` first; the ddsperf row shows n/a when Cyclone's ddsperf is missing.
add_test(NAME bench_smoke
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/latency_bench.sh ${CMAKE_BINARY_DIR} --quick)
set_tests_properties(bench_smoke PROPERTIES LABELS "bench" TIMEOUT 300 RUN_SERIAL TRUE)
# The pipeline driver, quick, both vendors, the main job and the hand-off variant: checks only that
# every run produced its figures.
add_test(NAME pipeline_bench_smoke
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/pipeline_bench.sh ${CMAKE_BINARY_DIR} --quick
                 --variants "main node_thread")
set_tests_properties(pipeline_bench_smoke PROPERTIES LABELS "bench" TIMEOUT 300 RUN_SERIAL TRUE)
