# rgbd_gateway: OpenPose --write_json files + depth (16-bit PNG / OpenNI2) -> keypoints + depth topics.
find_package(nlohmann_json 3 REQUIRED)
# 16-bit depth PNGs: libpng through mimic_png (libs/core).

# OpenNI2 depth devices: optional (Debian libopenni2-dev).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(OPENNI2 QUIET IMPORTED_TARGET libopenni2)
endif()
option(MIMIC_OPENNI2 "rgbd_gateway: OpenNI2 depth devices (needs libopenni2-dev)" ${OPENNI2_FOUND})

add_library(mimic_rgbd_gateway STATIC src/openpose_json.cpp src/frame_files.cpp src/openni2_depth.cpp)
target_include_directories(mimic_rgbd_gateway PUBLIC include)
target_link_libraries(mimic_rgbd_gateway
  PUBLIC mimic_core
  PRIVATE nlohmann_json::nlohmann_json mimic_png mimic_options)
if(MIMIC_OPENNI2 AND OPENNI2_FOUND)
  target_compile_definitions(mimic_rgbd_gateway PRIVATE MIMIC_HAVE_OPENNI2)
  target_link_libraries(mimic_rgbd_gateway PRIVATE PkgConfig::OPENNI2)
  message(STATUS "rgbd_gateway: OpenNI2 depth devices enabled")
else()
  message(STATUS "rgbd_gateway: OpenNI2 not found (libopenni2-dev): depth_source openni2 disabled")
endif()

add_executable(rgbd_gateway src/node.cpp)
target_link_libraries(rgbd_gateway PRIVATE mimic_rgbd_gateway mimic_video mimic_options)
