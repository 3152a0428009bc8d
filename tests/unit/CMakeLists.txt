add_executable(core_unit_test config_test.cpp sequence_test.cpp introspect_test.cpp cdr_robustness_test.cpp
  loop_test.cpp step_driver_test.cpp)
# the robustness test drives TypeSupport directly (internal to the core)
target_include_directories(core_unit_test PRIVATE ${PROJECT_SOURCE_DIR}/libs/core/internal)
target_link_libraries(core_unit_test PRIVATE mimic_test_support mimic_options)
gtest_discover_tests(core_unit_test PROPERTIES TIMEOUT 30 LABELS unit)

add_executable(motion_unit_test motion_test.cpp)
target_link_libraries(motion_unit_test PRIVATE mimic_motion mimic_test_support mimic_options)
gtest_discover_tests(motion_unit_test PROPERTIES TIMEOUT 30 LABELS unit)

# mimic_png, checked against OpenCV's imgcodecs as an independent PNG codec
find_path(MIMIC_UNIT_OPENCV_INCLUDE opencv2/imgcodecs.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(MIMIC_UNIT_OPENCV_CORE opencv_core REQUIRED)
find_library(MIMIC_UNIT_OPENCV_IMGCODECS opencv_imgcodecs REQUIRED)
find_package(ZLIB REQUIRED)
add_executable(png_unit_test png_test.cpp)
target_include_directories(png_unit_test SYSTEM PRIVATE ${MIMIC_UNIT_OPENCV_INCLUDE})
target_link_libraries(png_unit_test PRIVATE mimic_png GTest::gtest_main ZLIB::ZLIB
  ${MIMIC_UNIT_OPENCV_IMGCODECS} ${MIMIC_UNIT_OPENCV_CORE} mimic_options)
gtest_discover_tests(png_unit_test PROPERTIES TIMEOUT 30 LABELS unit)
