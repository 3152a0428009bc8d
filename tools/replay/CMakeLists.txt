# mimic_replay: real motion into the pipeline (see README.md).
#   mimic_replay_core  the capture file format (record / replay of raw datagrams)
#   mimic_replay       the executable (mimic::run<ReplayNode>): BVH -> MVN UDP stream and/or
#                      operator/skeleton; UDP -> capture file; capture file -> UDP
add_library(mimic_replay_core STATIC src/capture.cpp)
target_include_directories(mimic_replay_core PUBLIC include)
target_link_libraries(mimic_replay_core PUBLIC mimic_core PRIVATE mimic_options)

add_executable(mimic_replay src/main.cpp src/replay_node.cpp)
target_link_libraries(mimic_replay PRIVATE mimic_replay_core mimic_motion mimic_mvn_gateway_node mimic_options)
