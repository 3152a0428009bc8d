# mimic_record / mimic_play tests (docs/recording.md), ctest label `record`:
#   record_unit_test     MCAP writer/reader and CDR codec in-process (every message type, truncation,
#                        corruption)
#   record_process_test  the real executables over DDS: an in-test publisher of every message type and
#                        mimic_replay (BVH -> operator/skeleton) -> mimic_record -> MCAP -> mimic_play ->
#                        test readers (field by field; speed 0 / 1 / 4, stepped); bad files; the
#                        recording decoded by Foxglove's @mcap/core + @foxglove/omgidl-serialization
#                        (foxglove/decode.mjs; the npm packages pinned by foxglove/package-lock.json,
#                        installed with `npm ci` into this build dir at test time); ROS 2 topics
#                        (rt/joint_states, rt/tf) recorded as rosbag2 does, decoded by Foxglove's
#                        @foxglove/rosmsg2-serialization and played back
add_executable(record_unit_test unit_test.cpp)
target_link_libraries(record_unit_test PRIVATE mimic_record_core mimic_test_support mimic_options)
gtest_discover_tests(record_unit_test TEST_PREFIX "record." PROPERTIES TIMEOUT 60 LABELS record)

find_program(MIMIC_NODE_EXE node)
find_program(MIMIC_NPM_EXE npm)
add_executable(record_process_test process_test.cpp)
target_link_libraries(record_process_test PRIVATE mimic_record_core mimic_ros2 mimic_test_support
                                                  mimic_options)
target_compile_definitions(record_process_test PRIVATE
  MIMIC_RECORD_EXE="$<TARGET_FILE:mimic_record>"
  MIMIC_PLAY_EXE="$<TARGET_FILE:mimic_play>"
  MIMIC_REPLAY_EXE="$<TARGET_FILE:mimic_replay>"
  RECORD_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  FOXGLOVE_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/foxglove/decode.mjs"
  NODE_EXE="${MIMIC_NODE_EXE}"
  NPM_EXE="${MIMIC_NPM_EXE}")
add_dependencies(record_process_test mimic_record mimic_play mimic_replay)
# the pinned Foxglove packages: `npm ci` installs exactly what the lock names
configure_file(foxglove/package.json ${CMAKE_CURRENT_BINARY_DIR}/node/package.json COPYONLY)
configure_file(foxglove/package-lock.json ${CMAKE_CURRENT_BINARY_DIR}/node/package-lock.json COPYONLY)
gtest_discover_tests(record_process_test TEST_PREFIX "record." PROPERTIES TIMEOUT 120 LABELS record)

# Throughput figures (never asserted): build/<b>/tests/record/record_bench
if(MIMIC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(record_bench record_bench.cpp)
  target_link_libraries(record_bench PRIVATE mimic_record_core benchmark::benchmark mimic_options)
endif()

# Recordings are external bytes: libFuzzer target (preset fuzz).
if(COMMAND mimic_fuzz_target)
  mimic_fuzz_target(fuzz_record SOURCES fuzz_record.cpp LIBS mimic_record_core)
endif()
