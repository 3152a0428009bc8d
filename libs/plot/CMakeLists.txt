# mimic_plot: line plots to PNG (OpenCV imgproc drawing, libpng through mimic_png): the monitor's
# and the latency report's figures, the calibration report's. No DDS.
# Debian's per-module OpenCV -dev packages ship no CMake config: find them directly.
find_path(MIMIC_OPENCV_INCLUDE opencv2/imgproc.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(MIMIC_OPENCV_CORE opencv_core REQUIRED)
find_library(MIMIC_OPENCV_IMGPROC opencv_imgproc REQUIRED)
add_library(mimic_plot STATIC src/plot.cpp)
target_include_directories(mimic_plot PUBLIC include
  # mimic/core/expected.hpp only (header-only: tl::expected); no DDS is linked.
  $<TARGET_PROPERTY:mimic_core,INTERFACE_INCLUDE_DIRECTORIES>)
target_include_directories(mimic_plot SYSTEM PRIVATE ${MIMIC_OPENCV_INCLUDE})
target_link_libraries(mimic_plot PUBLIC tl::expected
  PRIVATE mimic_png ${MIMIC_OPENCV_IMGPROC} ${MIMIC_OPENCV_CORE} mimic_options)
