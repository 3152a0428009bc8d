# pose_estimator tests: logic units, accuracy on the virtual RGB-D camera with real CMU motion,
# real processes (virtual_rgbd / rgbd_gateway -> pose_estimator -> probe), and a benchmark.
add_executable(pose_estimator_unit_test estimator_unit_test.cpp)
target_link_libraries(pose_estimator_unit_test PRIVATE mimic_pose_estimator mimic_test_support mimic_options)
gtest_discover_tests(pose_estimator_unit_test PROPERTIES TIMEOUT 30 LABELS unit)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/accuracy_test.cpp)
add_executable(pose_estimator_accuracy_test accuracy_test.cpp)
target_link_libraries(pose_estimator_accuracy_test PRIVATE mimic_virtual_camera mimic_test_support mimic_options)
target_compile_definitions(pose_estimator_accuracy_test PRIVATE
  MIMIC_CMU_0101="/usr/share/assimp/models/BVH/01_01.bvh" $<$<CONFIG:Debug>:MIMIC_ACCURACY_QUICK>)
if(MIMIC_SANITIZE OR MIMIC_TSAN)
  target_compile_definitions(pose_estimator_accuracy_test PRIVATE MIMIC_ACCURACY_QUICK)
endif()
gtest_discover_tests(pose_estimator_accuracy_test PROPERTIES TIMEOUT 300 LABELS accuracy)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/process_test.cpp AND TARGET rgbd_gateway)
add_executable(pose_estimator_process_test process_test.cpp)
target_link_libraries(pose_estimator_process_test PRIVATE mimic_virtual_camera mimic_rgbd_gateway mimic_test_support mimic_options)
target_compile_definitions(pose_estimator_process_test PRIVATE
  POSE_ESTIMATOR_EXE="$<TARGET_FILE:pose_estimator>"
  VIRTUAL_RGBD_EXE="$<TARGET_FILE:virtual_rgbd>"
  RGBD_GATEWAY_EXE="$<TARGET_FILE:rgbd_gateway>")
add_dependencies(pose_estimator_process_test pose_estimator virtual_rgbd rgbd_gateway)
gtest_discover_tests(pose_estimator_process_test PROPERTIES TIMEOUT 120 LABELS integration)
endif()

if(MIMIC_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/estimator_bench.cpp)
  find_package(benchmark REQUIRED)
  add_executable(pose_estimator_bench estimator_bench.cpp)
  target_link_libraries(pose_estimator_bench PRIVATE mimic_virtual_camera mimic_rgbd_gateway benchmark::benchmark mimic_options)
  target_compile_definitions(pose_estimator_bench PRIVATE MIMIC_CMU_0101="/usr/share/assimp/models/BVH/01_01.bvh")
  # smoke run: completes, prints figures; never asserts on time
  add_test(NAME pose_estimator_bench_smoke COMMAND pose_estimator_bench --benchmark_min_time=0.05)
  set_tests_properties(pose_estimator_bench_smoke PROPERTIES TIMEOUT 120 LABELS bench
                       FAIL_REGULAR_EXPRESSION "ERROR OCCURRED")
endif()
