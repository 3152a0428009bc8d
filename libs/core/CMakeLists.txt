# mimic_core: the DDS facade (two backends), config, logging, runtime. The only library that
# includes vendor DDS headers; they stay private.
add_library(mimic_core STATIC
  src/dds.cpp
  src/fastdds_backend.cpp
  src/cyclone_backend.cpp
  src/runtime.cpp
  src/step_driver.cpp
  src/estop.cpp
  src/source_filter.cpp)
target_include_directories(mimic_core PUBLIC include PRIVATE internal)
# Cyclone's DDS-Security plugins (Debian: outside the loader path, named by full path at run time)
find_library(MIMIC_CYCLONE_SECURITY_AUTH dds_security_auth
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian REQUIRED)
get_filename_component(MIMIC_CYCLONE_SECURITY_LIBDIR ${MIMIC_CYCLONE_SECURITY_AUTH} DIRECTORY)
set_source_files_properties(src/cyclone_backend.cpp PROPERTIES
  COMPILE_DEFINITIONS MIMIC_CYCLONE_SECURITY_LIBDIR="${MIMIC_CYCLONE_SECURITY_LIBDIR}")
target_link_libraries(mimic_core
  PUBLIC mimic_msgs yaml-cpp spdlog::spdlog tl::expected Threads::Threads
  PRIVATE mimic_options mimic_security fastrtps CycloneDDS::ddsc CLI11::CLI11)

# mimic_png: PNG in memory / on disk (libpng) for plots and depth images, without DDS, so the
# learning library links it too; OpenCV's imgcodecs (and GDAL behind it) stays out of the images.
find_package(PNG REQUIRED)
add_library(mimic_png STATIC src/png.cpp)
set_target_properties(mimic_png PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(mimic_png PUBLIC include)
target_link_libraries(mimic_png PUBLIC tl::expected PRIVATE PNG::PNG mimic_options)
