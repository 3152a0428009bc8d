# video_splitter: robot/camera -> operator/stereo_view (side-by-side JPEG stereo), README.md.
# The JPEG codec is libs/video.
find_path(MIMIC_OPENCV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(MIMIC_OPENCV_CORE opencv_core REQUIRED)
find_library(MIMIC_OPENCV_IMGPROC opencv_imgproc REQUIRED)
# Stereo composition and adaptation logic (OpenCV imgproc). No DDS.
add_library(mimic_video_splitter STATIC src/stereo.cpp src/adaptive.cpp)
target_include_directories(mimic_video_splitter PUBLIC include)
target_include_directories(mimic_video_splitter SYSTEM PUBLIC ${MIMIC_OPENCV_INCLUDE})
target_link_libraries(mimic_video_splitter
  PUBLIC mimic_video ${MIMIC_OPENCV_IMGPROC} ${MIMIC_OPENCV_CORE}
  PRIVATE mimic_options)

add_executable(video_splitter src/main.cpp src/node.cpp)
target_link_libraries(video_splitter PRIVATE mimic_video_splitter mimic_options)
