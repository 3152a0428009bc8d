# retargeter: operator input (body pose, skeleton, headset, gamepad) -> robot joint targets,
# walking and hand targets (issue 4; docs/retargeting.md).
find_package(Eigen3 REQUIRED)

# Logic library: mappings, walking, modes, hand IK. No DDS (message types only, for decoding).
add_library(mimic_retargeter STATIC
  src/rotations.cpp
  src/arm_geometry.cpp
  src/body_input.cpp
  src/mapping.cpp
  src/walking.cpp
  src/modes.cpp
  src/hand_ik.cpp
  src/retargeter.cpp)
target_include_directories(mimic_retargeter PUBLIC include)
target_link_libraries(mimic_retargeter PUBLIC Eigen3::Eigen mimic_robot_model mimic_core PRIVATE yaml-cpp mimic_options)

add_executable(retargeter src/main.cpp src/node.cpp src/learned.cpp)
target_link_libraries(retargeter PRIVATE mimic_retargeter mimic_learning mimic_options)
