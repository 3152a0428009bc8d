# robot_adapter: a simulated robot (MuJoCo 2.2 or kinematic) behind robot/joint_command (README.md).
find_package(urdfdom REQUIRED)
find_library(MUJOCO_LIB mujoco REQUIRED)          # Debian: libmujoco-dev (2.2.2)
find_path(MUJOCO_INCLUDE mujoco/mujoco.h REQUIRED)
find_library(ESPEAK_NG_LIB espeak-ng REQUIRED)    # Debian: libespeak-ng-dev
find_path(ESPEAK_NG_INCLUDE espeak-ng/speak_lib.h REQUIRED)
# EGL / OSMesa are loaded with dlopen at run time (gl_context.cpp): only their headers are needed.
find_path(EGL_INCLUDE EGL/egl.h REQUIRED)         # libegl-dev
find_path(OSMESA_INCLUDE GL/osmesa.h REQUIRED)    # libosmesa6-dev

# Logic library: backends, URDF -> MJCF, camera, speech, command logic. No DDS endpoints.
add_library(mimic_robot_adapter STATIC
  src/kinematic_backend.cpp
  src/mjcf.cpp
  src/mujoco_backend.cpp
  src/gl_context.cpp
  src/camera.cpp
  src/speech.cpp
  src/logic.cpp)
target_include_directories(mimic_robot_adapter PUBLIC include ${MUJOCO_INCLUDE}
  PRIVATE ${urdfdom_INCLUDE_DIRS} ${ESPEAK_NG_INCLUDE} ${EGL_INCLUDE} ${OSMESA_INCLUDE})
target_link_libraries(mimic_robot_adapter
  PUBLIC mimic_robot_model mimic_core mimic_msgs ${MUJOCO_LIB} Threads::Threads
  PRIVATE ${urdfdom_LIBRARIES} ${ESPEAK_NG_LIB} ${CMAKE_DL_LIBS} mimic_options)

add_executable(robot_adapter src/main.cpp src/node.cpp)
target_link_libraries(robot_adapter PRIVATE mimic_robot_adapter mimic_options)
