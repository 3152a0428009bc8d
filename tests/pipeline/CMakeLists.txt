# Tests across components (real processes of several components together).
#   pipeline_test  the safety filter killed mid-run: the robot adapter holds and reports it
set_property(DIRECTORY PROPERTY LABELS pipeline)
if(TARGET robot_adapter AND TARGET safety_filter)
  add_executable(pipeline_test safety_loss_test.cpp)
  target_link_libraries(pipeline_test PRIVATE mimic_robot_model mimic_test_support mimic_options)
  target_compile_definitions(pipeline_test PRIVATE
    ROBOT_ADAPTER_EXE="$<TARGET_FILE:robot_adapter>"
    SAFETY_FILTER_EXE="$<TARGET_FILE:safety_filter>")
  add_dependencies(pipeline_test robot_adapter safety_filter)
  gtest_discover_tests(pipeline_test PROPERTIES TIMEOUT 120 LABELS integration)
endif()
