# viewer: operator/stereo_view -> libjpeg-turbo -> SDL2 window or headless measurement (README.md).
find_package(SDL2 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_path(MIMIC_OPENCV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(MIMIC_OPENCV_CORE opencv_core REQUIRED)
find_library(MIMIC_OPENCV_IMGPROC opencv_imgproc REQUIRED)

# Statistics and frame checks (no DDS, no SDL).
add_library(mimic_viewer STATIC src/stats.cpp)
target_include_directories(mimic_viewer PUBLIC include)
target_link_libraries(mimic_viewer PUBLIC mimic_video PRIVATE mimic_options)

add_executable(viewer src/main.cpp src/node.cpp src/display.cpp)
target_include_directories(viewer SYSTEM PRIVATE ${MIMIC_OPENCV_INCLUDE})
target_link_libraries(viewer PRIVATE mimic_viewer mimic_video SDL2::SDL2 nlohmann_json::nlohmann_json
  ${MIMIC_OPENCV_IMGPROC} ${MIMIC_OPENCV_CORE} mimic_options)
