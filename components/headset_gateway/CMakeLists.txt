# headset_gateway: operator/headset from OpenHMD or a UDP pose stream (README.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OPENHMD REQUIRED IMPORTED_TARGET openhmd)  # Debian: libopenhmd-dev

# Logic library: frames, packet codec, stream validation, UDP socket, OpenHMD device. No DDS.
add_library(mimic_headset_gateway STATIC
  src/packet.cpp
  src/pose_stream.cpp
  src/udp_receiver.cpp
  src/openhmd_headset.cpp)
target_include_directories(mimic_headset_gateway PUBLIC include)
target_link_libraries(mimic_headset_gateway
  PUBLIC mimic_core
  PRIVATE PkgConfig::OPENHMD mimic_options)

add_executable(headset_gateway src/main.cpp src/node.cpp)
target_link_libraries(headset_gateway PRIVATE mimic_headset_gateway mimic_options)

# Reference sender of the UDP pose datagram (docs/devices.md).
add_executable(headset_udp_send src/udp_send_main.cpp)
target_link_libraries(headset_udp_send PRIVATE mimic_headset_gateway mimic_options)
