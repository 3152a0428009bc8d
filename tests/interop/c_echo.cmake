# mimic_c_echo: a test-only echo program written in C against Cyclone DDS's C API, with types
# generated from the SAME idl/*.idl by Cyclone's own `idlc` C generator (not fastddsgen). The
# wire-compatibility test runs it against mimic processes (fastddsgen C++ types on both the Fast
# DDS and the Cyclone backend) to prove that an independent implementation of the IDL agrees with
# ours on the wire.
#
# Included from tests/interop/CMakeLists.txt; every path is relative to PROJECT_SOURCE_DIR /
# CMAKE_CURRENT_BINARY_DIR, so it does not depend on the including directory.

# The Debian cyclonedds-dev package exports no CycloneDDS::idlc target; fall back to PATH.
if(TARGET CycloneDDS::idlc)
  set(MIMIC_IDLC CycloneDDS::idlc)
  set(_mimic_idlc_depends CycloneDDS::idlc)
else()
  find_program(MIMIC_IDLC idlc REQUIRED)
  set(_mimic_idlc_depends ${MIMIC_IDLC})
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(_c_echo_idl_dir ${PROJECT_SOURCE_DIR}/idl)
set(_c_echo_out ${CMAKE_CURRENT_BINARY_DIR}/c_echo_gen)
# mimic's IDL and the ROS 2 types (idl/ros2/, ROS 2's DDS type names)
set(_c_echo_files common body video devices robot safety
  ros2/builtin_interfaces ros2/std_msgs ros2/geometry_msgs ros2/sensor_msgs ros2/tf2_msgs
  ros2/trajectory_msgs ros2/rmw_dds_common)

set(_c_echo_idl "")
foreach(file ${_c_echo_files})
  list(APPEND _c_echo_idl ${_c_echo_idl_dir}/${file}.idl)
endforeach()

# idlc C output: <name>.c/.h per IDL file. Only the main file's own types are emitted; an
# `#include "common.idl"` becomes `#include "common.h"`, resolved through the output dir.
# Every file depends on all IDL files because of those includes.
set(_c_echo_sources "")
foreach(file ${_c_echo_files})
  get_filename_component(name ${file} NAME)
  add_custom_command(
    OUTPUT ${_c_echo_out}/${name}.c ${_c_echo_out}/${name}.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_c_echo_out}
    COMMAND ${MIMIC_IDLC} -l c -I ${_c_echo_idl_dir} -I ${_c_echo_idl_dir}/ros2 -o ${_c_echo_out} ${_c_echo_idl_dir}/${file}.idl
    DEPENDS ${_c_echo_idl} ${_mimic_idlc_depends}
    COMMENT "idlc (C) ${name}.idl"
    VERBATIM)
  list(APPEND _c_echo_sources ${_c_echo_out}/${name}.c)
endforeach()

# The table of top-level messages {"mimic::msg::X", &mimic_msg_X_desc}. mimic_idlgen.py also
# writes its C++ companions (reflect.hpp, all.hpp, type_support.cpp) into the same dir; unused here.
set(_c_echo_py ${PROJECT_SOURCE_DIR}/cmake/mimic_idlgen.py)
add_custom_command(
  OUTPUT ${_c_echo_out}/cyclone_c_types.c
  COMMAND ${Python3_EXECUTABLE} ${_c_echo_py} --out ${_c_echo_out} --c-table ${_c_echo_idl}
  DEPENDS ${_c_echo_idl} ${_c_echo_py}
  COMMENT "mimic_idlgen: Cyclone C type table"
  VERBATIM)

add_executable(mimic_c_echo
  ${PROJECT_SOURCE_DIR}/tests/interop/c_echo.c
  ${_c_echo_out}/cyclone_c_types.c
  ${_c_echo_sources})
set_target_properties(mimic_c_echo PROPERTIES
  LINKER_LANGUAGE C
  C_STANDARD 99
  C_STANDARD_REQUIRED ON
  C_EXTENSIONS OFF)
target_include_directories(mimic_c_echo PRIVATE ${_c_echo_out})
target_link_libraries(mimic_c_echo PRIVATE CycloneDDS::ddsc mimic_options)
# generated code is not ours to warn about (cyclone_c_types.c includes every generated header)
set_source_files_properties(${_c_echo_sources} ${_c_echo_out}/cyclone_c_types.c
  PROPERTIES COMPILE_OPTIONS -w)
