# mvn_gateway: the Xsens MVN network stream (UDP) -> operator/body_pose.
#   mimic_mvn_gateway  protocol parser, reassembly/sequence decoder, encoder: pure logic
#                            (no DDS, no sockets; only tl::expected), unit-tested and fuzzed
#   mimic_mvn_gateway_node   UDP socket, BodyPose conversion, the node (DDS through the facade)
#   mvn_gateway              the executable: mimic::run<MvnGatewayNode>
add_library(mimic_mvn_gateway STATIC src/protocol.cpp src/decoder.cpp src/encoder.cpp)
target_include_directories(mimic_mvn_gateway PUBLIC include)
target_link_libraries(mimic_mvn_gateway PUBLIC tl::expected PRIVATE mimic_options)

add_library(mimic_mvn_gateway_node STATIC src/udp.cpp src/body_pose.cpp src/node.cpp)
target_include_directories(mimic_mvn_gateway_node PUBLIC include PRIVATE src)
target_link_libraries(mimic_mvn_gateway_node PUBLIC mimic_mvn_gateway mimic_core PRIVATE mimic_options)

add_executable(mvn_gateway src/main.cpp)
target_include_directories(mvn_gateway PRIVATE src)
target_link_libraries(mvn_gateway PRIVATE mimic_mvn_gateway_node mimic_options)

# The default config must stay identical to `mvn_gateway --print-config` (checked by a test).
set(MVN_GATEWAY_CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/config/mvn_gateway.yaml CACHE INTERNAL "")
