# mimic_train: trains and evaluates the learned mapping offline (libs/learning; README.md there).
add_executable(mimic_train src/main.cpp)
target_link_libraries(mimic_train PRIVATE mimic_learning_training CLI11::CLI11 mimic_options)
