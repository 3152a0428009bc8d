# Video path tests (camera_gateway, video_splitter, viewer): docs/video.md.
#   video_unit_test     logic: pattern/marker, stereo split, pre-distortion, JPEG, checks, adaptation
#   video_process_test  the three executables as real processes over DDS (headless viewer):
#                       pipeline, stamps, file source, bad input, vanished camera, adaptation
#   video_xvfb_test     camera -> splitter -> viewer window under Xvfb, checked on a screenshot
#   video_bench         Google Benchmark (not in ctest): split+resize+encode, decode
#   lossy_link          TUN forwarder with random loss, used by netns_loss.sh when iptables is absent
#   glass_to_glass.sh, netns_loss.sh  the 60 s measurements (scripts, not ctest)
find_package(nlohmann_json 3 REQUIRED)
find_path(MIMIC_OPENCV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(MIMIC_OPENCV_CORE opencv_core REQUIRED)
find_library(MIMIC_OPENCV_IMGPROC opencv_imgproc REQUIRED)

add_executable(video_unit_test unit_test.cpp)
target_include_directories(video_unit_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(video_unit_test PRIVATE mimic_video_splitter mimic_viewer mimic_video
  mimic_test_support mimic_options)
gtest_discover_tests(video_unit_test TEST_PREFIX "video." PROPERTIES TIMEOUT 20 LABELS unit)

set(video_exe_defs
  CAMERA_GATEWAY_EXE="$<TARGET_FILE:camera_gateway>"
  VIDEO_SPLITTER_EXE="$<TARGET_FILE:video_splitter>"
  VIEWER_EXE="$<TARGET_FILE:viewer>")

add_executable(video_process_test process_test.cpp)
target_include_directories(video_process_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(video_process_test PRIVATE mimic_video_splitter mimic_camera_gateway mimic_test_support
  nlohmann_json::nlohmann_json mimic_options)
target_compile_definitions(video_process_test PRIVATE ${video_exe_defs})
add_dependencies(video_process_test camera_gateway video_splitter viewer)
# OpenCV's videoio device probing (libusb, dlclose'd backend plugins) and SDL2/Mesa under Xvfb
# leave allocations LeakSanitizer cannot symbolise, so tests/lsan.supp cannot name them: leak
# checking is off for the tests that open a capture device or a window (ASan's other checks stay on).
set(MIMIC_VIDEO_NOLEAK_ENV "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:new_delete_type_mismatch=0")
gtest_discover_tests(video_process_test TEST_PREFIX "video." TEST_FILTER "-CameraGatewayTest.MissingCamera*"
  PROPERTIES TIMEOUT 20 LABELS integration)
gtest_discover_tests(video_process_test TEST_PREFIX "video." TEST_FILTER "CameraGatewayTest.MissingCamera*"
  PROPERTIES TIMEOUT 20 LABELS integration ENVIRONMENT "${MIMIC_VIDEO_NOLEAK_ENV}")

add_executable(video_xvfb_test xvfb_test.cpp)
target_include_directories(video_xvfb_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(video_xvfb_test PRIVATE mimic_video_splitter mimic_video mimic_test_support
  mimic_options)
target_compile_definitions(video_xvfb_test PRIVATE ${video_exe_defs})
add_dependencies(video_xvfb_test camera_gateway video_splitter viewer)
gtest_discover_tests(video_xvfb_test TEST_PREFIX "video." PROPERTIES TIMEOUT 20 LABELS integration
  ENVIRONMENT "${MIMIC_VIDEO_NOLEAK_ENV}")

add_executable(lossy_link lossy_link.cpp)
target_link_libraries(lossy_link PRIVATE mimic_options)

if(MIMIC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(video_bench video_bench.cpp)
  target_link_libraries(video_bench PRIVATE mimic_video_splitter mimic_video benchmark::benchmark mimic_options)
endif()
