# robot_adapter: a simulated robot (MuJoCo 2.2 or kinematic) behind robot/joint_command (README.md).
find_package(urdfdom REQUIRED)
find_library(MUJOCO_LIB mujoco REQUIRED)          # Debian: libmujoco-dev (2.2.2)
find_path(MUJOCO_INCLUDE mujoco/mujoco.h REQUIRED)
find_library(ESPEAK_NG_LIB espeak-ng REQUIRED)    # Debian: libespeak-ng-dev
find_path(ESPEAK_NG_INCLUDE espeak-ng/speak_lib.h REQUIRED)
# EGL / OSMesa are loaded with dlopen at run time (gl_context.cpp): only their headers are needed.
find_path(EGL_INCLUDE EGL/egl.h REQUIRED)         # libegl-dev
find_path(OSMESA_INCLUDE GL/osmesa.h REQUIRED)    # libosmesa6-dev

# Logic library: backends, URDF -> MJCF, camera, speech, command logic. DDS endpoints only in the
# ros2 backend (the robot's own ROS 2 topics, through the facade).
add_library(mimic_robot_adapter STATIC
  src/kinematic_backend.cpp
  src/mjcf.cpp
  src/mujoco_backend.cpp
  src/gl_context.cpp
  src/camera.cpp
  src/speech.cpp
  src/logic.cpp
  src/ros2_backend.cpp)
target_include_directories(mimic_robot_adapter PUBLIC include ${MUJOCO_INCLUDE}
  PRIVATE ${urdfdom_INCLUDE_DIRS} ${ESPEAK_NG_INCLUDE} ${EGL_INCLUDE} ${OSMESA_INCLUDE})
target_link_libraries(mimic_robot_adapter
  PUBLIC mimic_robot_model mimic_core mimic_msgs mimic_ros2 ${MUJOCO_LIB} Threads::Threads
  PRIVATE ${urdfdom_LIBRARIES} ${ESPEAK_NG_LIB} ${CMAKE_DL_LIBS} mimic_options)

add_executable(robot_adapter src/main.cpp src/node.cpp)
target_link_libraries(robot_adapter PRIVATE mimic_robot_adapter mimic_options)

# ros2_control_sim: a simulated ros2_control robot on ROS 2's topics (the ros2 backend's peer when
# no ROS 2 robot is at hand: docs/ros2.md)
add_executable(ros2_control_sim src/ros2_control_sim.cpp)
target_link_libraries(ros2_control_sim PRIVATE mimic_robot_adapter mimic_options)
