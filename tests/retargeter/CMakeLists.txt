# retargeter tests (docs/retargeting.md).
#   retargeter_unit_test     hand-computed cases: rotations, arm geometry, walking, modes, mapping files,
#                            recorded motion (CMU 01_01) -> targets within the URDF limits, hand IK
#   retargeter_process_test  real processes: mimic_replay -> UDP -> mvn_gateway -> retargeter -> DDS probe
#   retargeter_bench         Google Benchmark: retargeter step for the full NAO, IK per hand target
set_property(DIRECTORY PROPERTY LABELS retargeter)

add_executable(retargeter_unit_test rotations_test.cpp mapping_test.cpp hand_ik_test.cpp)
target_link_libraries(retargeter_unit_test PRIVATE mimic_retargeter_logic mimic_motion GTest::gtest GTest::gtest_main mimic_options)
gtest_discover_tests(retargeter_unit_test PROPERTIES TIMEOUT 60 LABELS unit)
