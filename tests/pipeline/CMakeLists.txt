# Tests across components (real processes of several components together).
#   pipeline_test  the safety filter killed mid-run: the robot adapter holds and reports it;
#                  an e-stop survives kill -9 of the filter and the adapter (persisted latch);
#                  the adversarial soak (safety_soak -> filter -> adapter, mimic monitor the oracle);
#                  the gamepad's e-stop button (simulated pad -> gamepad_gateway -> filter + adapter)
set_property(DIRECTORY PROPERTY LABELS pipeline)
if(TARGET robot_adapter AND TARGET safety_filter AND TARGET gamepad_gateway)
  # safety_soak: the adversarial operator of the soak (also run by tests/bench/safety_soak.sh)
  add_executable(safety_soak safety_soak.cpp)
  target_link_libraries(safety_soak PRIVATE mimic_core mimic_robot_model mimic_options)
  add_executable(pipeline_test safety_loss_test.cpp estop_restart_test.cpp soak_test.cpp gamepad_estop_test.cpp)
  target_link_libraries(pipeline_test PRIVATE mimic_robot_model mimic_test_support mimic_options)
  target_compile_definitions(pipeline_test PRIVATE
    ROBOT_ADAPTER_EXE="$<TARGET_FILE:robot_adapter>"
    SAFETY_FILTER_EXE="$<TARGET_FILE:safety_filter>"
    SAFETY_ESTOP_EXE="$<TARGET_FILE:safety_estop>"
    SAFETY_SOAK_EXE="$<TARGET_FILE:safety_soak>"
    MIMIC_CLI_EXE="$<TARGET_FILE:mimic>"
    GAMEPAD_GATEWAY_EXE="$<TARGET_FILE:gamepad_gateway>")
  find_package(nlohmann_json 3 REQUIRED)
  target_link_libraries(pipeline_test PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(pipeline_test robot_adapter safety_filter safety_estop safety_soak mimic gamepad_gateway)
  gtest_discover_tests(pipeline_test PROPERTIES TIMEOUT 120 LABELS integration)
endif()
