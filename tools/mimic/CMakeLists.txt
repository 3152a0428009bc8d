# mimic_latency: the computations of `mimic latency` and `mimic latency compare` without DDS
# (summary statistics, stage table, hop matching, clock-offset arithmetic, the ddsperf runner and
# its output parser, the comparison of saved runs); unit-tested in tests/mimic_cli.
find_package(nlohmann_json 3 REQUIRED)
add_library(mimic_latency STATIC latency/src/summary.cpp latency/src/stages.cpp
  latency/src/clock_offset.cpp latency/src/hops.cpp latency/src/ddsperf.cpp latency/src/compare.cpp)
target_include_directories(mimic_latency PUBLIC latency/include
  # mimic/core/{expected,log,clock,exec_path}.hpp only (header-only); no DDS is linked.
  $<TARGET_PROPERTY:mimic_core,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(mimic_latency PUBLIC nlohmann_json::nlohmann_json tl::expected spdlog::spdlog
  PRIVATE mimic_options)

# `mimic`: the operator-facing CLI (ping/pong latency probe, topics/echo introspection, pipeline
# monitor, latency, calibrate, security).
add_executable(mimic src/main.cpp src/probe.cpp src/introspection.cpp src/calibrate.cpp
  src/monitor.cpp src/latency_main.cpp src/latency_node.cpp src/latency_compare.cpp
  src/calibration_script.cpp src/security.cpp)
target_link_libraries(mimic PRIVATE mimic_core mimic_latency mimic_retargeter
  mimic_learning_training mimic_plot mimic_robot_model mimic_security yaml-cpp mimic_options)
# latency's JSON (the monitor's and latency's stacked PNGs come from libs/plot)
target_link_libraries(mimic PRIVATE nlohmann_json::nlohmann_json)
