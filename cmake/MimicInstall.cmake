# `cmake --install`: every executable of components/ and tools/ into bin/, robot profiles into
# share/mimic/robots (RobotProfile also looks there through $MIMIC_ROBOTS_DIR), the shipped
# component configs into share/mimic/config. Used by docker/Dockerfile and tests/deploy --from-build.
include(GNUInstallDirs)


mimic_collect_targets(${PROJECT_SOURCE_DIR}/components component_exes EXECUTABLE)
mimic_collect_targets(${PROJECT_SOURCE_DIR}/tools tool_exes EXECUTABLE)
install(TARGETS ${component_exes} ${tool_exes} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# `cmake --build --target mimic_executables`: every shipped executable, no tests or benchmarks
# (what ./setup.sh builds; ./test.sh builds the rest)
add_custom_target(mimic_executables DEPENDS ${component_exes} ${tool_exes})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/robots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mimic/robots)
file(GLOB shipped_configs ${PROJECT_SOURCE_DIR}/components/*/config/*.yaml)
install(FILES ${shipped_configs} DESTINATION ${CMAKE_INSTALL_DATADIR}/mimic/config)
