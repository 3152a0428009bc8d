# mimic_sim_operator: a simulated operator imitating the robot's demonstrations (calibration runs
# without a person; the human model is in src/human_model.hpp, docs/retargeting.md).
find_package(Eigen3 REQUIRED)
add_library(mimic_sim_operator_core STATIC src/human_model.cpp)
target_include_directories(mimic_sim_operator_core PUBLIC src)
target_link_libraries(mimic_sim_operator_core PUBLIC Eigen3::Eigen PRIVATE mimic_options)
add_executable(mimic_sim_operator src/main.cpp src/node.cpp)
target_link_libraries(mimic_sim_operator PRIVATE mimic_sim_operator_core mimic_robot_model mimic_core mimic_options)
