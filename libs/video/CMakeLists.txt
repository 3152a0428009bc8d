# mimic_video: the video path's pixels, shared by camera_gateway, video_splitter, viewer and the
# tests. No DDS, no OpenCV: the time-stamped test pattern and its marker codec (plain pixel
# buffers), JPEG through libjpeg-turbo (TurboJPEG API) and the frame checks on decoded images.
find_package(PkgConfig REQUIRED)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)  # Debian: libturbojpeg0-dev

add_library(mimic_video STATIC src/pattern.cpp src/jpeg.cpp src/image_check.cpp)
target_include_directories(mimic_video PUBLIC include)
target_link_libraries(mimic_video PUBLIC mimic_core PRIVATE PkgConfig::TURBOJPEG mimic_options)
