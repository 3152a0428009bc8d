# `mimic`: the operator-facing CLI (ping/pong latency probe, topics/echo introspection).
add_executable(mimic src/main.cpp src/probe.cpp src/introspection.cpp)
target_link_libraries(mimic PRIVATE mimic_core mimic_options)
