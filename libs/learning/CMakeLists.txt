# mimic_learning: the learned mapping of seed 000 / seed 004 (README.md): datasets and models as
# protobuf files, per-joint MLP inference (WindowedPredictor), PSO / Levenberg-Marquardt / Adam
# trainers, evaluation, the calibration report's plots (through libs/plot). No DDS. Two
# libraries: mimic_learning (inference: the retargeter) and mimic_learning_training.
# CLI: mimic_train (tools/train).
find_package(Eigen3 REQUIRED)
find_package(Protobuf REQUIRED)            # Debian protobuf-compiler + libprotobuf-dev 3.21
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# Generated protobuf code: its own library, built without the project's warning flags.
protobuf_generate_cpp(MIMIC_LEARNING_PROTO_SRCS MIMIC_LEARNING_PROTO_HDRS proto/mimic_learning.proto)
add_library(mimic_learning_proto STATIC ${MIMIC_LEARNING_PROTO_SRCS} ${MIMIC_LEARNING_PROTO_HDRS})
target_include_directories(mimic_learning_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR} ${Protobuf_INCLUDE_DIRS})
target_link_libraries(mimic_learning_proto PUBLIC protobuf::libprotobuf)
set_target_properties(mimic_learning_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Inference: what the retargeter links (models and datasets on disk, the per-joint networks, the
# windowed predictor).
add_library(mimic_learning STATIC
  src/dataset.cpp
  src/model.cpp
  src/io.cpp
  src/mlp.cpp
  src/predictor.cpp)
target_include_directories(mimic_learning PUBLIC include
  # mimic/core/expected.hpp only (header-only: tl::expected); no DDS is linked.
  $<TARGET_PROPERTY:mimic_core,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(mimic_learning
  PUBLIC tl::expected
  PRIVATE mimic_learning_proto mimic_options)

# Training: what `mimic calibrate`, mimic_train and the tests link (trainers, evaluation, the
# calibration pipeline and its report's plots).
add_library(mimic_learning_training STATIC
  src/kernel.cpp
  src/trainer.cpp
  src/pso.cpp
  src/lm.cpp
  src/adam.cpp
  src/training.cpp
  src/evaluation.cpp
  src/pipeline.cpp)
target_link_libraries(mimic_learning_training
  PUBLIC mimic_learning Threads::Threads
  PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json mimic_plot mimic_options)
# The SIMD kernel: a * b + c -> FMA; vector-extension ABI notes are irrelevant (all inlined).
set_source_files_properties(src/kernel.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=fast;-Wno-psabi")
# Inference: let GCC -O2 vectorise the loops over hidden units (trip count known at run time).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")  # a GCC option (the fuzz preset builds with clang)
  set_source_files_properties(src/mlp.cpp PROPERTIES COMPILE_OPTIONS "-fvect-cost-model=dynamic")
endif()

