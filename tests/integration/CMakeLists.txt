find_program(FAST_DISCOVERY_SERVER fast-discovery-server REQUIRED)
foreach(t runtime_test shm_test)
  if(t STREQUAL runtime_test)
    add_executable(${t} runtime_test.cpp facade_test.cpp cli_test.cpp)
  else()
    add_executable(${t} ${t}.cpp)
  endif()
  target_link_libraries(${t} PRIVATE mimic_test_support mimic_options)
  target_compile_definitions(${t} PRIVATE MIMIC_CLI_EXE="$<TARGET_FILE:mimic>")
  add_dependencies(${t} mimic)
  target_compile_definitions(${t} PRIVATE FAST_DISCOVERY_SERVER_EXE="${FAST_DISCOVERY_SERVER}")
endforeach()
gtest_discover_tests(runtime_test PROPERTIES TIMEOUT 60 LABELS integration)
# /dev/shm is host-wide: the leftover check must not overlap with other tests.
gtest_discover_tests(shm_test PROPERTIES TIMEOUT 60 LABELS integration RUN_SERIAL TRUE)

# undecodable samples: a Cyclone C writer of an idlc type named like mimic's Probe (not_a_probe.idl)
if(TARGET CycloneDDS::idlc)
  set(_bad_idlc CycloneDDS::idlc)
else()
  find_program(MIMIC_IDLC idlc REQUIRED)
  set(_bad_idlc ${MIMIC_IDLC})
endif()
set(_bad_out ${CMAKE_CURRENT_BINARY_DIR}/bad_writer_gen)
add_custom_command(
  OUTPUT ${_bad_out}/not_a_probe.c ${_bad_out}/not_a_probe.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_bad_out}
  COMMAND ${_bad_idlc} -l c -o ${_bad_out} ${CMAKE_CURRENT_SOURCE_DIR}/not_a_probe.idl
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/not_a_probe.idl ${_bad_idlc}
  COMMENT "idlc (C) not_a_probe.idl"
  VERBATIM)
add_executable(mimic_c_bad_writer c_bad_writer.c ${_bad_out}/not_a_probe.c)
set_target_properties(mimic_c_bad_writer PROPERTIES LINKER_LANGUAGE C C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_include_directories(mimic_c_bad_writer PRIVATE ${_bad_out})
target_link_libraries(mimic_c_bad_writer PRIVATE CycloneDDS::ddsc mimic_options)
set_source_files_properties(${_bad_out}/not_a_probe.c PROPERTIES COMPILE_OPTIONS -w)
add_executable(malformed_sample_test malformed_sample_test.cpp)
target_link_libraries(malformed_sample_test PRIVATE mimic_test_support mimic_options)
target_compile_definitions(malformed_sample_test PRIVATE MIMIC_CLI_EXE="$<TARGET_FILE:mimic>"
  MIMIC_RECORD_EXE="$<TARGET_FILE:mimic_record>" MIMIC_C_BAD_WRITER_EXE="$<TARGET_FILE:mimic_c_bad_writer>")
add_dependencies(malformed_sample_test mimic mimic_record mimic_c_bad_writer)
gtest_discover_tests(malformed_sample_test PROPERTIES TIMEOUT 120 LABELS integration)

# shipped config files == --print-config: one test per file found at configure time, named after
# it (shipped_config.<file>). A file whose name is no executable target fails its test (the
# executable is passed empty); files of folders left out with MIMIC_EXCLUDE get no test.
file(GLOB shipped_yaml CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/components/*/config/*.yaml ${PROJECT_SOURCE_DIR}/tools/*/config/*.yaml)
add_executable(shipped_config_test shipped_config_test.cpp)
target_link_libraries(shipped_config_test PRIVATE mimic_test_support mimic_options)
set(shipped_all "")
foreach(y ${shipped_yaml})
  get_filename_component(exe_name ${y} NAME_WE)
  get_filename_component(folder ${y} DIRECTORY)
  get_filename_component(folder ${folder} DIRECTORY)
  get_filename_component(folder ${folder} NAME)
  if(folder IN_LIST MIMIC_EXCLUDE)
    message(STATUS "shipped_config: ${y} not checked (${folder} is in MIMIC_EXCLUDE)")
    continue()
  endif()
  set(exe "")
  set(type "")
  if(TARGET ${exe_name})
    get_target_property(type ${exe_name} TYPE)
  endif()
  if(type STREQUAL "EXECUTABLE")
    set(exe "$<TARGET_FILE:${exe_name}>")
    add_dependencies(shipped_config_test ${exe_name})
  endif()
  string(APPEND shipped_all "${exe}=${y}|")
  add_test(NAME shipped_config.${exe_name} COMMAND shipped_config_test --exe=${exe} --yaml=${y})
  set_tests_properties(shipped_config.${exe_name} PROPERTIES TIMEOUT 60 LABELS integration)
endforeach()
# run without arguments, the executable checks every file of this list
target_compile_definitions(shipped_config_test PRIVATE "MIMIC_SHIPPED_CONFIGS=\"${shipped_all}\"")
