# Real-time properties (docs/latency.md, "Real-time settings").
#   steady_alloc_test       the safety filter's cycle and the retargeter's step allocate nothing
#                           once warm (operator new counted while they run)
set_property(DIRECTORY PROPERTY LABELS realtime)

add_executable(steady_alloc_test steady_alloc_test.cpp)
target_link_libraries(steady_alloc_test PRIVATE mimic_safety_filter mimic_retargeter mimic_motion
  GTest::gtest GTest::gtest_main mimic_options)
gtest_discover_tests(steady_alloc_test TEST_PREFIX "realtime." PROPERTIES TIMEOUT 120 LABELS unit)

#   realtime_process_test   realtime.priority / cpus / lock_memory of a running safety_filter, read
#                           from /proc (every thread SCHED_FIFO on the CPU); without the privilege a
#                           start-up error naming the key (exit 3); bad values exit 2
add_executable(realtime_process_test process_test.cpp)
target_link_libraries(realtime_process_test PRIVATE mimic_test_support mimic_options)
target_compile_definitions(realtime_process_test PRIVATE SAFETY_FILTER_EXE="$<TARGET_FILE:safety_filter>")
add_dependencies(realtime_process_test safety_filter)
gtest_discover_tests(realtime_process_test TEST_PREFIX "realtime." PROPERTIES TIMEOUT 120 LABELS integration)
