# mimic_retargeter_logic: the analytic mappings (issue 4); pure logic, no DDS.
find_package(Eigen3 REQUIRED)
add_library(mimic_retargeter_logic STATIC src/rotations.cpp)
target_include_directories(mimic_retargeter_logic PUBLIC include)
target_link_libraries(mimic_retargeter_logic PUBLIC Eigen3::Eigen PRIVATE mimic_options)
