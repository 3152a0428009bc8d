# `mimic`: the operator-facing CLI (ping/pong latency probe, topics/echo introspection, pipeline
# monitor, calibrate).
add_executable(mimic src/main.cpp src/probe.cpp src/introspection.cpp src/calibrate.cpp src/monitor.cpp src/calibration_script.cpp)
target_link_libraries(mimic PRIVATE mimic_core mimic_retargeter_logic mimic_learning mimic_robot_model yaml-cpp mimic_options)
