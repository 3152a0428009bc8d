add_executable(core_unit_test config_test.cpp sequence_test.cpp introspect_test.cpp cdr_robustness_test.cpp)
# the robustness test drives TypeSupport directly (internal to the core)
target_include_directories(core_unit_test PRIVATE ${PROJECT_SOURCE_DIR}/components/core/internal)
target_link_libraries(core_unit_test PRIVATE mimic_test_support mimic_options)
gtest_discover_tests(core_unit_test PROPERTIES TIMEOUT 30 LABELS unit)

add_executable(motion_unit_test motion_test.cpp)
target_link_libraries(motion_unit_test PRIVATE mimic_motion mimic_test_support mimic_options)
gtest_discover_tests(motion_unit_test PROPERTIES TIMEOUT 30 LABELS unit)
