# mvn_gateway and mimic_replay tests (docs/operator_input.md).
#   mvn_gateway_unit_test         parser/decoder against datagrams built from the spec (no I/O)
#   mvn_gateway_integration_test  real processes: mimic_replay -> UDP -> mvn_gateway -> DDS probe
#   mvn_gateway_bench             Google Benchmark: decode (+convert, +publish) per sample
#   mvn_sustained_bench           240 Hz for a while through the real processes: counts arrivals
#   fuzz_mvn_datagram             libFuzzer (preset fuzz), seeds in fuzz_corpus/
# every test here (and in bench/) also carries the label mvn_gateway: ctest -L mvn_gateway
set_property(DIRECTORY PROPERTY LABELS mvn_gateway)

add_executable(mvn_gateway_unit_test protocol_test.cpp)
target_link_libraries(mvn_gateway_unit_test PRIVATE mimic_mvn_gateway_node mimic_test_support mimic_options)
gtest_discover_tests(mvn_gateway_unit_test PROPERTIES TIMEOUT 30 LABELS unit)

add_executable(mvn_gateway_integration_test integration_test.cpp)
target_link_libraries(mvn_gateway_integration_test PRIVATE mimic_mvn_gateway mimic_motion mimic_test_support mimic_options)
target_compile_definitions(mvn_gateway_integration_test PRIVATE
  MVN_GATEWAY_EXE="$<TARGET_FILE:mvn_gateway>"
  MVN_REPLAY_EXE="$<TARGET_FILE:mimic_replay>"
)
add_dependencies(mvn_gateway_integration_test mvn_gateway mimic_replay)
gtest_discover_tests(mvn_gateway_integration_test PROPERTIES TIMEOUT 120 LABELS integration)

# libFuzzer target (preset "fuzz"). The parser sources are compiled into the target itself so they
# get the fuzzer's coverage instrumentation (a linked static library would not).
set(MVN_GATEWAY_SRC ${PROJECT_SOURCE_DIR}/components/mvn_gateway/src)
mimic_fuzz_target(fuzz_mvn_datagram
  SOURCES fuzz_mvn_datagram.cpp ${MVN_GATEWAY_SRC}/protocol.cpp ${MVN_GATEWAY_SRC}/decoder.cpp
  LIBS tl::expected)
if(MIMIC_FUZZ)
  target_include_directories(fuzz_mvn_datagram PRIVATE ${PROJECT_SOURCE_DIR}/components/mvn_gateway/include)
  # every seed once (a crash on a valid datagram fails at once), then 20 s grown from the seeds
  add_test(NAME fuzz_seeds_fuzz_mvn_datagram COMMAND fuzz_mvn_datagram -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz_mvn_corpus)
  add_test(NAME fuzz_corpus_fuzz_mvn_datagram
           COMMAND fuzz_mvn_datagram ${CMAKE_CURRENT_BINARY_DIR}/fuzz_mvn_corpus ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus
                   -max_total_time=20 -rss_limit_mb=2048)
  set_tests_properties(fuzz_seeds_fuzz_mvn_datagram fuzz_corpus_fuzz_mvn_datagram PROPERTIES TIMEOUT 120 LABELS fuzz)
endif()

if(MIMIC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
