# retargeter tests (docs/retargeting.md).
#   retargeter_unit_test     hand-computed cases: rotations, arm geometry, walking, modes, mapping files,
#                            recorded motion (CMU 01_01) -> targets within the URDF limits, hand IK
#   retargeter_process_test  real processes: mimic_replay -> UDP -> mvn_gateway -> retargeter -> DDS probe
#   retargeter_bench         Google Benchmark: retargeter step for the full NAO, IK per hand target
set_property(DIRECTORY PROPERTY LABELS retargeter)

add_executable(retargeter_unit_test rotations_test.cpp mapping_test.cpp hand_ik_test.cpp)
target_link_libraries(retargeter_unit_test PRIVATE mimic_retargeter mimic_motion GTest::gtest GTest::gtest_main mimic_options)
gtest_discover_tests(retargeter_unit_test PROPERTIES TIMEOUT 60 LABELS unit)

add_executable(retargeter_process_test process_test.cpp)
target_link_libraries(retargeter_process_test PRIVATE mimic_robot_model mimic_test_support mimic_options)
target_compile_definitions(retargeter_process_test PRIVATE
  RETARGETER_EXE="$<TARGET_FILE:retargeter>"
  MVN_GATEWAY_EXE="$<TARGET_FILE:mvn_gateway>"
  MIMIC_REPLAY_EXE="$<TARGET_FILE:mimic_replay>")
add_dependencies(retargeter_process_test retargeter mvn_gateway mimic_replay)
gtest_discover_tests(retargeter_process_test PROPERTIES TIMEOUT 120 LABELS integration)

if(MIMIC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(retargeter_bench retargeter_bench.cpp)
  target_link_libraries(retargeter_bench PRIVATE mimic_retargeter mimic_motion benchmark::benchmark mimic_options)
endif()

# a whole calibration session (about 2 minutes): needs the robot adapter and the safety filter
if(TARGET robot_adapter AND TARGET safety_filter)
  find_package(nlohmann_json 3 REQUIRED)
  add_executable(calibration_test calibration_test.cpp)
  target_link_libraries(calibration_test PRIVATE mimic_robot_model mimic_test_support nlohmann_json::nlohmann_json mimic_options)
  target_compile_definitions(calibration_test PRIVATE
    RETARGETER_EXE="$<TARGET_FILE:retargeter>"
    ROBOT_ADAPTER_EXE="$<TARGET_FILE:robot_adapter>"
    SAFETY_FILTER_EXE="$<TARGET_FILE:safety_filter>"
    SAFETY_ESTOP_EXE="$<TARGET_FILE:safety_estop>"
    SIM_OPERATOR_EXE="$<TARGET_FILE:mimic_sim_operator>"
    MIMIC_EXE="$<TARGET_FILE:mimic>")
  add_dependencies(calibration_test retargeter robot_adapter safety_filter safety_estop mimic_sim_operator mimic)
  gtest_discover_tests(calibration_test PROPERTIES TIMEOUT 400 LABELS "integration;long")
endif()
