# mimic_ros2: ROS 2 on the wire without ROS (docs/ros2.md): ROS 2 topic names <-> DDS topic names
# ("rt/..."), ROS 2 time <-> nanoseconds, the ROS 2 message types' C++ names, joint-name maps.
# The types themselves are IDL (idl/ros2/, in mimic_msgs); no DDS vendor here.
add_library(mimic_ros2 STATIC src/names.cpp src/joint_map.cpp)
target_include_directories(mimic_ros2 PUBLIC include
  # mimic/core/expected.hpp only (header-only: tl::expected)
  ${PROJECT_SOURCE_DIR}/libs/core/include)
target_link_libraries(mimic_ros2 PUBLIC mimic_msgs tl::expected PRIVATE mimic_options)
