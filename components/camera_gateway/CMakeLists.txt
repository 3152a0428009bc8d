# camera_gateway: robot/camera from a camera, a video file or the time-stamped test pattern (README.md);
# the pattern itself is libs/video.
# Debian's per-module OpenCV -dev packages ship no CMake config: find the modules directly.
find_path(MIMIC_OPENCV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(MIMIC_OPENCV_CORE opencv_core REQUIRED)
find_library(MIMIC_OPENCV_IMGPROC opencv_imgproc REQUIRED)
find_library(MIMIC_OPENCV_VIDEOIO opencv_videoio REQUIRED)

# Capture through OpenCV's VideoCapture (devices, files). No DDS.
add_library(mimic_camera_gateway STATIC src/capture.cpp)
target_include_directories(mimic_camera_gateway PUBLIC include)
target_include_directories(mimic_camera_gateway SYSTEM PUBLIC ${MIMIC_OPENCV_INCLUDE})
target_link_libraries(mimic_camera_gateway
  PUBLIC mimic_core mimic_video ${MIMIC_OPENCV_VIDEOIO} ${MIMIC_OPENCV_IMGPROC} ${MIMIC_OPENCV_CORE}
  PRIVATE mimic_options)

add_executable(camera_gateway src/main.cpp src/node.cpp)
target_link_libraries(camera_gateway PRIVATE mimic_camera_gateway mimic_options)
