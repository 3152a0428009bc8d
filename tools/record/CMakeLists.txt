# mimic_record / mimic_play: recording of mimic and ROS 2 topics to MCAP (CDR payloads + OMG IDL
# or ROS 2 .msg schemas) and replay (see README.md, docs/recording.md).
#   (the MCAP writer/reader, CDR helpers, schemas and typed taps: libs/record, mimic_record_core)
#   mimic_record       mimic::run<RecordNode>: topics -> .mcap, per-topic rates / bytes / gaps
#   mimic_play         mimic::run<PlayNode>: .mcap -> topics (original timing, faster, stepped)

add_executable(mimic_record src/record_main.cpp src/record_node.cpp)
target_link_libraries(mimic_record PRIVATE mimic_record_core mimic_ros2 mimic_options)

add_executable(mimic_play src/play_main.cpp src/play_node.cpp)
target_link_libraries(mimic_play PRIVATE mimic_record_core mimic_ros2 mimic_options)
