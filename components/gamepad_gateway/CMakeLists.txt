# gamepad_gateway: operator/gamepad from SDL2 game controllers (README.md).
find_package(SDL2 REQUIRED)  # Debian: libsdl2-dev (2.26)

# Logic library: SDL value mapping, the SDL game-controller poller with hot-plug, the publish
# schedule, and the SDL virtual-pad device simulator. No DDS.
add_library(mimic_gamepad_gateway STATIC
  src/mapping.cpp
  src/sdl_gamepads.cpp
  src/virtual_pad.cpp
  src/gateway.cpp)
target_include_directories(mimic_gamepad_gateway PUBLIC include)
target_link_libraries(mimic_gamepad_gateway
  PUBLIC mimic_core
  PRIVATE SDL2::SDL2 mimic_options)

add_executable(gamepad_gateway src/main.cpp src/node.cpp)
target_link_libraries(gamepad_gateway PRIVATE mimic_gamepad_gateway mimic_options)
