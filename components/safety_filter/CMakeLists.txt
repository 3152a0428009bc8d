# safety_filter: joint targets -> safe joint commands (README.md, docs/safety.md).
find_package(Eigen3 REQUIRED)

# Logic library: the whole chain without DDS (unit tests, property tests, benchmarks).
add_library(mimic_safety_filter STATIC
  src/moving_average.cpp
  src/kalman.cpp
  src/limiter.cpp
  src/jump.cpp
  src/deadman.cpp
  src/status.cpp
  src/target_check.cpp
  src/smoothing.cpp
  src/mode.cpp
  src/walk.cpp
  src/filter.cpp)
target_include_directories(mimic_safety_filter PUBLIC include)
target_link_libraries(mimic_safety_filter PUBLIC mimic_robot_model mimic_core Eigen3::Eigen PRIVATE mimic_options)

add_executable(safety_filter src/main.cpp src/node.cpp)
target_link_libraries(safety_filter PRIVATE mimic_safety_filter mimic_options)

# Operator tool: engage / reset the e-stop and wait for the filter's confirmation.
add_executable(safety_estop src/estop_main.cpp)
target_link_libraries(safety_estop PRIVATE mimic_core mimic_options)
