# console: the operator console in a browser + the Foxglove WebSocket protocol (docs/console.md).
# HTTP + WebSocket: Boost.Beast (Debian's libboost1.74-dev, header-only; TLS through Asio's
# OpenSSL stream). The page (web/) is plain HTML/JS/CSS, no build step: copied beside the
# executable in the build tree, installed to share/mimic/console/web.
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The protocols, the per-client outbox, the view (no DDS, unit-tested) and the server.
add_library(mimic_console STATIC src/protocol.cpp src/view.cpp src/server.cpp src/child.cpp)
target_include_directories(mimic_console PUBLIC include)
target_link_libraries(mimic_console
  PUBLIC mimic_core mimic_msgs nlohmann_json::nlohmann_json Boost::headers OpenSSL::SSL
  PRIVATE mimic_options)
target_compile_definitions(mimic_console PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW)

add_executable(console src/main.cpp src/node.cpp)
target_link_libraries(console PRIVATE mimic_console mimic_record_core mimic_robot_model mimic_ros2
  mimic_video mimic_options)
target_compile_definitions(console PRIVATE
  MIMIC_CONSOLE_SOURCE_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web")

# the page beside the executable (build tree), copied again whenever one of its files changes
file(GLOB console_web_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/*)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web.stamp
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/web ${CMAKE_CURRENT_BINARY_DIR}/web
  COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_CURRENT_BINARY_DIR}/web.stamp
  DEPENDS ${console_web_files})
add_custom_target(console_web DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/web.stamp)
add_dependencies(console console_web)
include(GNUInstallDirs)
install(DIRECTORY web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mimic/console/web)
