# The browser console (docs/console.md), ctest label `console`:
#   console_unit_test     the page's requests, Foxglove frames, the outbox, the view (no sockets)
#   console_process_test  the real console process: page, token, TLS, bad configuration; Foxglove's
#                         own ws-protocol client decoding robot/joint_state with the advertised
#                         schema; malformed / huge frames, wrong tokens, 50 clients coming and
#                         vanishing (js/bad_clients.mjs) with the console's memory measured around
#   console_browser_test  Debian's chromium, headless, driven by puppeteer-core (js/console_page.mjs)
#                         against a running pipeline: every component alive, plots and cameras
#                         moving, the screenshot checked, e-stop click -> robot/joint_state hold
#                         (p99 reported), reset only after confirmation, never from a stale page,
#                         a killed component red within 2 s
set_property(DIRECTORY PROPERTY LABELS console)
find_package(nlohmann_json 3 REQUIRED)
if(NOT TARGET console)
  return()
endif()
add_executable(console_unit_test unit_test.cpp)
target_link_libraries(console_unit_test PRIVATE mimic_console GTest::gtest_main mimic_options)
gtest_discover_tests(console_unit_test TEST_PREFIX "console." PROPERTIES TIMEOUT 60 LABELS unit)

find_program(MIMIC_NODE_EXE node)
find_program(MIMIC_NPM_EXE npm)
find_program(MIMIC_CHROMIUM_EXE chromium)
find_program(MIMIC_OPENSSL_EXE openssl)
if(NOT MIMIC_NODE_EXE OR NOT MIMIC_NPM_EXE OR NOT MIMIC_CHROMIUM_EXE)
  # scripts/deps.sh installs Node.js, npm and chromium; without them these checks cannot run
  message(WARNING "tests/console: node / npm / chromium not found, the console's process tests are not built")
  return()
endif()
# the scripts and the pinned packages together in the build tree: `npm ci` installs exactly the lock
set(CONSOLE_JS_DIR ${CMAKE_CURRENT_BINARY_DIR}/js)
foreach(f package.json package-lock.json console_page.mjs foxglove_client.mjs bad_clients.mjs tls_check.mjs
    load_clients.mjs session.mjs)
  configure_file(js/${f} ${CONSOLE_JS_DIR}/${f} COPYONLY)
endforeach()
set(console_test_defs
  CONSOLE_EXE="$<TARGET_FILE:console>"
  CONSOLE_JS_DIR="${CONSOLE_JS_DIR}"
  NODE_EXE="${MIMIC_NODE_EXE}"
  NPM_EXE="${MIMIC_NPM_EXE}"
  CHROMIUM_EXE="${MIMIC_CHROMIUM_EXE}"
  OPENSSL_EXE="${MIMIC_OPENSSL_EXE}"
  ROBOT_ADAPTER_EXE="$<TARGET_FILE:robot_adapter>"
  SAFETY_FILTER_EXE="$<TARGET_FILE:safety_filter>"
  SAFETY_ESTOP_EXE="$<TARGET_FILE:safety_estop>"
  RETARGETER_EXE="$<TARGET_FILE:retargeter>"
  MVN_GATEWAY_EXE="$<TARGET_FILE:mvn_gateway>"
  MVN_REPLAY_EXE="$<TARGET_FILE:mimic_replay>"
  CAMERA_GATEWAY_EXE="$<TARGET_FILE:camera_gateway>"
  VIDEO_SPLITTER_EXE="$<TARGET_FILE:video_splitter>"
  SIM_OPERATOR_EXE="$<TARGET_FILE:mimic_sim_operator>")
add_executable(console_process_test process_test.cpp)
target_link_libraries(console_process_test PRIVATE mimic_robot_model mimic_record_core mimic_test_support
  nlohmann_json::nlohmann_json mimic_options)
target_compile_definitions(console_process_test PRIVATE ${console_test_defs})
add_dependencies(console_process_test console robot_adapter safety_filter safety_estop
  mimic_sim_operator mimic mimic_record)
# RUN_SERIAL: 50 clients, a calibration session's training, chromium-free but CPU-heavy (see below)
gtest_discover_tests(console_process_test TEST_PREFIX "console." TEST_FILTER "-ConsoleTools.*"
  PROPERTIES TIMEOUT 180 LABELS integration RUN_SERIAL TRUE)
# the calibration session trains a model: minutes under ASan (label slow_under_asan: .ci/run's
# ASan suite leaves it out, the release suite runs it)
gtest_discover_tests(console_process_test TEST_PREFIX "console." TEST_FILTER "ConsoleTools.*"
  PROPERTIES TIMEOUT 180 LABELS slow_under_asan RUN_SERIAL TRUE)

add_executable(console_browser_test browser_test.cpp)
target_link_libraries(console_browser_test PRIVATE mimic_robot_model mimic_test_support
  nlohmann_json::nlohmann_json mimic_options)
target_compile_definitions(console_browser_test PRIVATE ${console_test_defs}
  CONSOLE_SCREENSHOT_DIR="${CMAKE_CURRENT_BINARY_DIR}/screenshots")
add_dependencies(console_browser_test console robot_adapter safety_filter safety_estop retargeter
  mvn_gateway mimic_replay camera_gateway video_splitter)
# label `browser`: the release suite runs it; the ASan suite leaves it out (.ci/run: chromium beside
# eight sanitised processes on 2 cores buys no memory checking the process tests do not already do
# on the same server code)
# RUN_SERIAL: chromium and a whole pipeline take the 2 cores; beside them the suite's real-time
# checks (the soak's acceleration gate) would measure this test's load, not their code
gtest_discover_tests(console_browser_test TEST_PREFIX "console." PROPERTIES TIMEOUT 300
  LABELS browser RUN_SERIAL TRUE)
