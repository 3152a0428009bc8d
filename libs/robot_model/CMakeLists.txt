# mimic_robot_model: robot profiles (robots/<id>/<id>.yaml + URDF) with limits from the URDF and
# KDL chains built from urdfdom. Pure logic, no DDS.
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
add_library(mimic_robot_model STATIC src/profile.cpp src/motion_limits.cpp)
target_include_directories(mimic_robot_model PUBLIC include ${orocos_kdl_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})
target_link_libraries(mimic_robot_model PUBLIC ${orocos_kdl_LIBRARIES} mimic_core PRIVATE ${urdfdom_LIBRARIES} yaml-cpp mimic_options)
target_compile_definitions(mimic_robot_model PRIVATE MIMIC_SOURCE_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/robots")
