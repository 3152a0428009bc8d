# gamepad_gateway tests: logic units, the SDL poller in-process with SDL virtual joysticks
# (they exist only in the process that creates them) publishing through real DDS, and the
# gateway as a real process (its virtual_test_device simulator) observed through a probe.
find_package(SDL2 REQUIRED)

add_executable(gamepad_gateway_unit_test unit_test.cpp)
target_link_libraries(gamepad_gateway_unit_test PRIVATE mimic_gamepad_gateway SDL2::SDL2 mimic_test_support mimic_options)
gtest_discover_tests(gamepad_gateway_unit_test TEST_PREFIX "gamepad_gateway." PROPERTIES TIMEOUT 30 LABELS unit)

add_executable(gamepad_gateway_sdl_test sdl_test.cpp)
target_link_libraries(gamepad_gateway_sdl_test PRIVATE mimic_gamepad_gateway SDL2::SDL2 mimic_test_support mimic_options)
gtest_discover_tests(gamepad_gateway_sdl_test TEST_PREFIX "gamepad_gateway." PROPERTIES TIMEOUT 60 LABELS component)

add_executable(gamepad_gateway_test process_test.cpp)
target_link_libraries(gamepad_gateway_test PRIVATE mimic_test_support mimic_options)
target_compile_definitions(gamepad_gateway_test PRIVATE
  GAMEPAD_GATEWAY_EXE="$<TARGET_FILE:gamepad_gateway>"
  MIMIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(gamepad_gateway_test gamepad_gateway)
gtest_discover_tests(gamepad_gateway_test TEST_PREFIX "gamepad_gateway." PROPERTIES TIMEOUT 90 LABELS integration)
