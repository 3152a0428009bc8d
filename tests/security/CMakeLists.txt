# DDS-Security (docs/security.md).
#   security_unit_test     mimic_security without DDS: init / issue / revoke / show, the start-up
#                          checks (expired, other CA, tampered, revoked, key mode, symlinks), the
#                          roles against docs/topics.md
#   security_process_test  real processes and the vendors' plugins: all four vendor pairs, strangers
#                          and other-CA participants discover and reach nothing, the observer may
#                          not command, forged permissions reach no reader, start-up errors
set_property(DIRECTORY PROPERTY LABELS security)

add_executable(security_unit_test unit_test.cpp)
target_link_libraries(security_unit_test PRIVATE mimic_security mimic_test_support mimic_options)
target_compile_definitions(security_unit_test PRIVATE MIMIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(security_unit_test TEST_PREFIX "security." PROPERTIES TIMEOUT 60 LABELS unit)

add_executable(security_secure_writer secure_writer.cpp)
target_link_libraries(security_secure_writer PRIVATE mimic_core mimic_options)

add_executable(security_process_test process_test.cpp)
target_link_libraries(security_process_test PRIVATE mimic_test_support mimic_options)
target_compile_definitions(security_process_test PRIVATE MIMIC_CLI_EXE="$<TARGET_FILE:mimic>"
  SECURE_WRITER_EXE="$<TARGET_FILE:security_secure_writer>")
add_dependencies(security_process_test mimic security_secure_writer)
gtest_discover_tests(security_process_test TEST_PREFIX "security." PROPERTIES TIMEOUT 180 LABELS integration)
