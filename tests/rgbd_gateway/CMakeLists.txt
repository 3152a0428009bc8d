# rgbd_gateway tests: parser/PNG/follower units on files written by the tests, and the gateway as
# a real process observed by a probe participant.
find_path(MIMIC_OPENCV_INCLUDE opencv2/imgcodecs.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(MIMIC_OPENCV_CORE opencv_core REQUIRED)
find_library(MIMIC_OPENCV_IMGCODECS opencv_imgcodecs REQUIRED)

add_executable(rgbd_gateway_unit_test gateway_unit_test.cpp)
target_include_directories(rgbd_gateway_unit_test SYSTEM PRIVATE ${MIMIC_OPENCV_INCLUDE})
target_link_libraries(rgbd_gateway_unit_test PRIVATE mimic_rgbd_gateway mimic_test_support
  ${MIMIC_OPENCV_IMGCODECS} ${MIMIC_OPENCV_CORE} mimic_options)
gtest_discover_tests(rgbd_gateway_unit_test PROPERTIES TIMEOUT 30 LABELS unit)

add_executable(rgbd_gateway_process_test gateway_process_test.cpp)
target_include_directories(rgbd_gateway_process_test SYSTEM PRIVATE ${MIMIC_OPENCV_INCLUDE})
target_link_libraries(rgbd_gateway_process_test PRIVATE mimic_test_support
  ${MIMIC_OPENCV_IMGCODECS} ${MIMIC_OPENCV_CORE} mimic_options)
target_compile_definitions(rgbd_gateway_process_test PRIVATE RGBD_GATEWAY_EXE="$<TARGET_FILE:rgbd_gateway>")
add_dependencies(rgbd_gateway_process_test rgbd_gateway)
gtest_discover_tests(rgbd_gateway_process_test PROPERTIES TIMEOUT 90 LABELS integration)

# libFuzzer target for the OpenPose JSON parser (preset fuzz; ctest smoke run, label fuzz)
mimic_fuzz_target(fuzz_openpose_json SOURCES openpose_json_fuzz.cpp LIBS mimic_rgbd_gateway)
