# mimic_core: the DDS facade (two backends), config, logging, runtime. The only library that
# includes vendor DDS headers; they stay private.
add_library(mimic_core STATIC
  src/dds.cpp
  src/fastdds_backend.cpp
  src/cyclone_backend.cpp
  src/runtime.cpp)
target_include_directories(mimic_core PUBLIC include PRIVATE internal)
target_link_libraries(mimic_core
  PUBLIC mimic_msgs yaml-cpp spdlog::spdlog tl::expected Threads::Threads
  PRIVATE mimic_options fastrtps CycloneDDS::ddsc CLI11::CLI11)
