find_package(GTest REQUIRED)
include(GoogleTest)

add_library(mimic_test_support INTERFACE)
target_include_directories(mimic_test_support INTERFACE support)
target_link_libraries(mimic_test_support INTERFACE mimic_core GTest::gtest GTest::gtest_main)

add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(interop)
