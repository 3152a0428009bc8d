# mimic_motion: BVH parsing, forward kinematics, and the body-model mappings (MVN 23 segments,
# OpenPose BODY_25) from real recorded human motion. Pure logic, no DDS.
find_package(Eigen3 REQUIRED)
add_library(mimic_motion STATIC src/bvh.cpp src/body_model.cpp)
target_include_directories(mimic_motion PUBLIC include)
target_link_libraries(mimic_motion PUBLIC Eigen3::Eigen mimic_core PRIVATE mimic_options)
