# mimic_plot tests: the PNGs decoded back (OpenCV imgcodecs, test-only), series, ranges, bad input.
find_path(MIMIC_PLOT_TEST_OPENCV_INCLUDE opencv2/imgcodecs.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(MIMIC_PLOT_TEST_OPENCV_CORE opencv_core REQUIRED)
find_library(MIMIC_PLOT_TEST_OPENCV_IMGCODECS opencv_imgcodecs REQUIRED)
add_executable(plot_unit_test plot_test.cpp)
target_include_directories(plot_unit_test SYSTEM PRIVATE ${MIMIC_PLOT_TEST_OPENCV_INCLUDE})
target_link_libraries(plot_unit_test PRIVATE mimic_plot ${MIMIC_PLOT_TEST_OPENCV_IMGCODECS} ${MIMIC_PLOT_TEST_OPENCV_CORE}
  GTest::gtest GTest::gtest_main mimic_options)
gtest_discover_tests(plot_unit_test TEST_PREFIX "plot." PROPERTIES TIMEOUT 120 LABELS unit)
