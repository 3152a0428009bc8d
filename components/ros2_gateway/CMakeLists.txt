# ros2_gateway: mimic topics <-> ROS 2 topics on the same DDS domain (docs/ros2.md).
# Conversions and the mapping file: a library without DDS endpoints, unit-tested.
add_library(mimic_ros2_gateway STATIC src/convert.cpp src/mapping.cpp)
target_include_directories(mimic_ros2_gateway PUBLIC include)
target_link_libraries(mimic_ros2_gateway PUBLIC mimic_ros2 mimic_core mimic_msgs yaml-cpp
  PRIVATE mimic_motion mimic_options)

add_executable(ros2_gateway src/main.cpp src/node.cpp)
target_link_libraries(ros2_gateway PRIVATE mimic_ros2_gateway mimic_options)
