# pose_estimator: 2D keypoints + depth -> 3D skeleton of one tracked person (README.md), and the
# virtual RGB-D camera that feeds it real CMU motion with known ground truth.
find_package(Eigen3 REQUIRED)

# pure logic (no DDS): deprojection, depth repair, person selection, palm frames, stamp matching
add_library(mimic_pose_estimator STATIC
  src/geometry.cpp
  src/depth_sampler.cpp
  src/hand_frame.cpp
  src/person_selector.cpp
  src/estimator.cpp)
target_include_directories(mimic_pose_estimator PUBLIC include)
target_link_libraries(mimic_pose_estimator PUBLIC Eigen3::Eigen mimic_core PRIVATE mimic_options)

# virtual RGB-D camera (pure logic): BVH motion -> Keypoints2D + 16UC1 depth + ground truth
add_library(mimic_virtual_camera STATIC src/virtual_camera.cpp)
target_include_directories(mimic_virtual_camera PUBLIC include)
target_link_libraries(mimic_virtual_camera PUBLIC mimic_pose_estimator mimic_motion PRIVATE mimic_options)

add_executable(pose_estimator src/main.cpp src/node.cpp)
target_link_libraries(pose_estimator PRIVATE mimic_pose_estimator mimic_options)

add_executable(virtual_rgbd src/virtual_rgbd.cpp)
target_link_libraries(virtual_rgbd PRIVATE mimic_virtual_camera mimic_video mimic_options)
