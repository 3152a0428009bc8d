# mimic_learning tests: file formats, inference, windowed predictor, trainers, evaluation,
# and the mimic_train CLI as a real process. learning_bench: Google Benchmark (not in ctest).
find_path(MIMIC_LEARNING_TEST_OPENCV_INCLUDE opencv2/imgcodecs.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(MIMIC_LEARNING_TEST_OPENCV_CORE opencv_core REQUIRED)
find_library(MIMIC_LEARNING_TEST_OPENCV_IMGCODECS opencv_imgcodecs REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_executable(learning_unit_test
  dataset_test.cpp io_test.cpp mlp_test.cpp predictor_test.cpp trainer_test.cpp)
target_include_directories(learning_unit_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/libs/learning/src)  # trainer_test checks the SIMD kernel
target_include_directories(learning_unit_test SYSTEM PRIVATE ${MIMIC_LEARNING_TEST_OPENCV_INCLUDE})
# mimic_learning_proto: io_test hand-crafts invalid protobuf messages.
target_link_libraries(learning_unit_test PRIVATE mimic_learning_training mimic_learning_proto
  ${MIMIC_LEARNING_TEST_OPENCV_IMGCODECS} ${MIMIC_LEARNING_TEST_OPENCV_CORE}
  GTest::gtest GTest::gtest_main mimic_options)
gtest_discover_tests(learning_unit_test TEST_PREFIX "learning." PROPERTIES TIMEOUT 120 LABELS unit)

add_executable(learning_cli_test cli_test.cpp)
target_include_directories(learning_cli_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(learning_cli_test SYSTEM PRIVATE ${MIMIC_LEARNING_TEST_OPENCV_INCLUDE})
target_link_libraries(learning_cli_test PRIVATE mimic_learning_training mimic_test_support
  nlohmann_json::nlohmann_json ${MIMIC_LEARNING_TEST_OPENCV_IMGCODECS}
  ${MIMIC_LEARNING_TEST_OPENCV_CORE} mimic_options)
target_compile_definitions(learning_cli_test PRIVATE MIMIC_TRAIN_EXE="$<TARGET_FILE:mimic_train>")
add_dependencies(learning_cli_test mimic_train)
gtest_discover_tests(learning_cli_test TEST_PREFIX "learning." PROPERTIES TIMEOUT 180 LABELS integration)

# Benchmarks print figures and never assert on time; run by hand:
#   build/<b>/tests/learning/learning_bench
if(MIMIC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(learning_bench learning_bench.cpp)
  target_include_directories(learning_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(learning_bench PRIVATE mimic_learning_training benchmark::benchmark mimic_options)
endif()

# Dataset / model files are external bytes: libFuzzer target (preset fuzz).
if(COMMAND mimic_fuzz_target)
  mimic_fuzz_target(fuzz_learning_io SOURCES fuzz_io.cpp LIBS mimic_learning)
endif()
