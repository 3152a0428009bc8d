# `cmake --install`: every executable of components/ and tools/ into bin/, robot profiles into
# share/mimic/robots (RobotProfile also looks there through $MIMIC_ROBOTS_DIR), the shipped
# component configs into share/mimic/config. Used by docker/Dockerfile and tests/deploy --from-build.
include(GNUInstallDirs)

function(_mimic_collect_executables dir out)
  set(found "")
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "EXECUTABLE")
      list(APPEND found ${t})
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(s IN LISTS subdirs)
    _mimic_collect_executables(${s} sub)
    list(APPEND found ${sub})
  endforeach()
  set(${out} ${found} PARENT_SCOPE)
endfunction()

_mimic_collect_executables(${PROJECT_SOURCE_DIR}/components component_exes)
_mimic_collect_executables(${PROJECT_SOURCE_DIR}/tools tool_exes)
install(TARGETS ${component_exes} ${tool_exes} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# `cmake --build --target mimic_executables`: every shipped executable, no tests or benchmarks
# (what ./setup.sh builds; ./test.sh builds the rest)
add_custom_target(mimic_executables DEPENDS ${component_exes} ${tool_exes})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/robots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mimic/robots)
file(GLOB shipped_configs ${PROJECT_SOURCE_DIR}/components/*/config/*.yaml)
install(FILES ${shipped_configs} DESTINATION ${CMAKE_INSTALL_DATADIR}/mimic/config)
