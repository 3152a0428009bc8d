# `mimic`: the operator-facing CLI (ping/pong latency probe, topics/echo introspection, pipeline
# monitor, latency, calibrate).
add_executable(mimic src/main.cpp src/probe.cpp src/introspection.cpp src/calibrate.cpp src/monitor.cpp src/latency.cpp src/calibration_script.cpp)
target_link_libraries(mimic PRIVATE mimic_core mimic_retargeter_logic mimic_learning_training mimic_plot mimic_robot_model yaml-cpp
  mimic_options)
# latency's JSON (the monitor's and latency's stacked PNGs come from libs/plot)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(mimic PRIVATE nlohmann_json::nlohmann_json)
